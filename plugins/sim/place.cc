#include "plugins/sim/place.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>
#include <set>
#include <sstream>

#include "engine/runtime/yaml_error.h"
#include "plugins/sim/catalogue.h"
#include "plugins/sim/place_gen.h"

namespace rir::sim {
namespace {

// Bounds of integers in a place file. A group of kMaxRepeat x kMaxRepeat
// copies is far beyond any building; an unbounded one only exhausts memory.
constexpr int64_t kMaxRepeat = 100;
constexpr int64_t kMaxLevel = 100;  // shelf boards

// Parse errors carry file:line; thrown inside the parser only and turned
// into a Status at its border.
struct ParseError {
  std::string message;
};

class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& what) {
    throw ParseError{Where(node) + what};
  }
  std::string Where(const YAML::Node& node) const {
    const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
    return file_ + ":" + std::to_string(line) + ": ";
  }
  int Line(const YAML::Node& node) const { return node.Mark().line + 1; }

  // A finite number (YAML's .nan and .inf are refused: every range check
  // below would let NaN through).
  double Num(const YAML::Node& n, const std::string& key) {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(n, key + " must be a number, got '" + Scalar(n) + "'");
    }
    if (!std::isfinite(v)) {
      Fail(n, key + " must be a finite number, got '" + Scalar(n) + "'");
    }
    return v;
  }
  // An integer in [lo, hi], checked before the conversion (undefined for a
  // double out of the target's range).
  int64_t Int(const YAML::Node& n, const std::string& key, int64_t lo,
              int64_t hi) {
    const double v = Num(n, key);
    if (v != std::floor(v) || v < static_cast<double>(lo) ||
        v > static_cast<double>(hi)) {
      Fail(n, key + " must be an integer in [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "], got '" + Scalar(n) + "'");
    }
    return static_cast<int64_t>(v);
  }
  // A number in [lo, hi].
  double Ranged(const YAML::Node& n, const std::string& key, double lo,
                double hi) {
    const double v = Num(n, key);
    if (v < lo || v > hi) {
      std::ostringstream os;
      os << key << " = " << Scalar(n) << " violates " << lo << " <= " << key
         << " <= " << hi;
      Fail(n, os.str());
    }
    return v;
  }
  // A light: position, intensity [0, 10], colour temperature (0 or
  // [1000, 20000] K).
  Light ParseLight(const YAML::Node& l, const std::string& what) {
    Keys(l, what, {"position_m", "intensity", "color_temperature_k"});
    Light light;
    light.line = Line(l);
    if (!l["position_m"]) Fail(l, what + " needs position_m");
    light.position_m = Vec3(l["position_m"], "position_m");
    if (l["intensity"]) {
      light.intensity = Ranged(l["intensity"], "intensity", 0, 10);
    }
    if (l["color_temperature_k"]) {
      light.color_temperature_k = Temperature(l["color_temperature_k"]);
    }
    return light;
  }
  double Temperature(const YAML::Node& n) {
    const double k = Num(n, "color_temperature_k");
    if (k != 0 && (k < 1000 || k > 20000)) {
      Fail(n, "color_temperature_k = " + Scalar(n) +
                  " must be 0 (neutral) or in [1000, 20000]");
    }
    return k;
  }
  uint32_t Seed(const YAML::Node& n, const std::string& key) {
    return static_cast<uint32_t>(Int(n, key, 0, 4294967295LL));
  }
  std::string Str(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) Fail(n, key + " must be a string");
    return n.Scalar();
  }
  std::vector<double> Nums(const YAML::Node& n, const std::string& key,
                           size_t count) {
    if (!n.IsSequence() || n.size() != count) {
      Fail(n, key + " must be a list of " + std::to_string(count) + " numbers");
    }
    std::vector<double> v;
    for (const auto& e : n) v.push_back(Num(e, key));
    return v;
  }
  Eigen::Vector2d Vec2(const YAML::Node& n, const std::string& key) {
    auto v = Nums(n, key, 2);
    return {v[0], v[1]};
  }
  Eigen::Vector3d Vec3(const YAML::Node& n, const std::string& key) {
    auto v = Nums(n, key, 3);
    return {v[0], v[1], v[2]};
  }
  // Rejects keys not in `allowed`, naming the closest list of keys.
  void Keys(const YAML::Node& n, const std::string& what,
            const std::set<std::string>& allowed) {
    if (!n.IsMap()) Fail(n, what + " must be a map");
    for (const auto& kv : n) {
      const std::string key = kv.first.Scalar();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(kv.first, "unknown key '" + key + "' in " + what +
                           " (allowed: " + list + ")");
      }
    }
  }
  static std::string Scalar(const YAML::Node& n) {
    return n.IsScalar() ? n.Scalar() : "<not a scalar>";
  }

  TextureSpec Texture(const YAML::Node& n, TextureSpec base) {
    Keys(n, "texture", {"recipe", "color", "color2", "seed"});
    if (n["recipe"]) base.recipe = Str(n["recipe"], "recipe");
    if (n["color"]) base.color = Vec3(n["color"], "color");
    if (n["color2"]) base.color2 = Vec3(n["color2"], "color2");
    if (n["seed"]) base.seed = Seed(n["seed"], "seed");
    return base;
  }

  ObjectPose Pose(const YAML::Node& n) {
    Keys(n, "pose", {"xy_m", "yaw_deg", "z_m", "on", "level"});
    ObjectPose p;
    if (!n["xy_m"]) Fail(n, "pose needs xy_m: [x, y]");
    p.xy_m = Vec2(n["xy_m"], "xy_m");
    if (n["yaw_deg"]) p.yaw_deg = Num(n["yaw_deg"], "yaw_deg");
    if (n["z_m"]) p.z_m = Num(n["z_m"], "z_m");
    if (n["on"]) p.on = Str(n["on"], "on");
    if (n["level"])
      p.level = static_cast<int>(Int(n["level"], "level", -1, kMaxLevel));
    return p;
  }

  PlaceObject Object(const YAML::Node& n) {
    Keys(n, "object",
         {"id", "model", "size_m", "pose", "texture", "textures", "twin_of"});
    PlaceObject o;
    o.line = Line(n);
    if (!n["id"]) Fail(n, "object needs an id");
    o.id = Str(n["id"], "id");
    if (!n["model"]) Fail(n, "object '" + o.id + "' needs a model");
    o.model = Str(n["model"], "model");
    const ModelInfo* info = FindModel(o.model);
    if (info == nullptr) {
      Fail(n["model"], "object '" + o.id + "': unknown model '" + o.model +
                           "' (known models: " + ModelNames() + ")");
    }
    o.size_m = n["size_m"] ? Vec3(n["size_m"], "size_m") : info->default_size_m;
    if ((o.size_m.array() <= 0).any()) {
      Fail(n["size_m"], "object '" + o.id + "': size_m must be > 0");
    }
    if (!n["pose"]) Fail(n, "object '" + o.id + "' needs a pose");
    o.pose = Pose(n["pose"]);
    for (size_t s = 0; s < info->slot_recipes.size(); ++s) {
      TextureSpec t;
      t.recipe = info->slot_recipes[s];
      t.color = info->slot_colors[s];
      t.seed =
          static_cast<uint32_t>(std::hash<std::string>{}(o.id) & 0x7fffffff);
      o.textures.push_back(t);
    }
    if (n["texture"]) o.textures[0] = Texture(n["texture"], o.textures[0]);
    if (n["textures"]) {
      const YAML::Node& list = n["textures"];
      if (!list.IsSequence() || list.size() > o.textures.size()) {
        Fail(list, "textures must be a list of at most " +
                       std::to_string(o.textures.size()) + " entries for " +
                       o.model);
      }
      for (size_t s = 0; s < list.size(); ++s) {
        o.textures[s] = Texture(list[s], o.textures[s]);
      }
    }
    if (n["twin_of"]) o.twin_of = Str(n["twin_of"], "twin_of");
    return o;
  }

  // A group repeats its objects on a grid; ids get "_<i>_<j>", supports
  // and twins inside the group are renamed alike, and `twins: true` keeps
  // one look for every copy.
  void Group(const YAML::Node& n, std::vector<PlaceObject>* out) {
    Keys(n, "group",
         {"group", "repeat", "spacing_m", "origin_m", "yaw_deg", "twins",
          "objects"});
    const std::string name = Str(n["group"], "group");
    int64_t rep[2] = {1, 1};
    if (n["repeat"]) {
      const YAML::Node& r = n["repeat"];
      if (!r.IsSequence() || r.size() != 2) {
        Fail(r, "repeat must be a list of 2 numbers");
      }
      for (size_t k = 0; k < 2; ++k) {
        rep[k] = Int(r[k], "repeat", 0, kMaxRepeat);
      }
    }
    const Eigen::Vector2d spacing = n["spacing_m"]
                                        ? Vec2(n["spacing_m"], "spacing_m")
                                        : Eigen::Vector2d(0, 0);
    const Eigen::Vector2d origin =
        n["origin_m"] ? Vec2(n["origin_m"], "origin_m") : Eigen::Vector2d(0, 0);
    const double yaw = n["yaw_deg"] ? Num(n["yaw_deg"], "yaw_deg") : 0.0;
    const bool twins = n["twins"] && n["twins"].as<bool>();
    if (!n["objects"] || !n["objects"].IsSequence()) {
      Fail(n, "group '" + name + "' needs a list of objects");
    }
    std::vector<PlaceObject> proto;
    std::set<std::string> local;
    for (const auto& e : n["objects"]) {
      proto.push_back(Object(e));
      local.insert(proto.back().id);
    }
    const double c = std::cos(yaw * M_PI / 180), s = std::sin(yaw * M_PI / 180);
    for (int i = 0; i < rep[0]; ++i) {
      for (int j = 0; j < rep[1]; ++j) {
        const std::string suffix =
            "_" + std::to_string(i) + "_" + std::to_string(j);
        const Eigen::Vector2d cell(i * spacing.x(), j * spacing.y());
        for (PlaceObject o : proto) {
          const Eigen::Vector2d local_xy = cell + o.pose.xy_m;
          o.pose.xy_m =
              origin + Eigen::Vector2d(c * local_xy.x() - s * local_xy.y(),
                                       s * local_xy.x() + c * local_xy.y());
          o.pose.yaw_deg += yaw;
          if (local.count(o.pose.on))
            o.pose.on = name + "." + o.pose.on + suffix;
          // A twin inside the cell is the same copy's object (the four
          // chairs of one table look alike, other tables' chairs differ).
          if (local.count(o.twin_of))
            o.twin_of = name + "." + o.twin_of + suffix;
          if (!twins) {
            for (auto& t : o.textures)
              t.seed = t.seed * 31u + i * 977u + j * 131u + 7u;
          }
          o.id = name + "." + o.id + suffix;
          out->push_back(o);
        }
      }
    }
  }

  void Objects(const YAML::Node& list, std::vector<PlaceObject>* out) {
    if (!list.IsSequence()) Fail(list, "objects must be a list");
    for (const auto& e : list) {
      if (e["group"]) {
        Group(e, out);
      } else {
        out->push_back(Object(e));
      }
    }
  }

  Room ParseRoom(const YAML::Node& n) {
    Keys(n, "room",
         {"name", "polygon_m", "wall_height_m", "wall", "floor", "ceiling"});
    Room r;
    r.line = Line(n);
    r.name = n["name"] ? Str(n["name"], "name") : "room";
    if (!n["polygon_m"] || !n["polygon_m"].IsSequence() ||
        n["polygon_m"].size() < 3) {
      Fail(n, "room '" + r.name + "' needs polygon_m with at least 3 points");
    }
    for (const auto& p : n["polygon_m"])
      r.polygon_m.push_back(Vec2(p, "polygon_m point"));
    if (n["wall_height_m"])
      r.wall_height_m = Num(n["wall_height_m"], "wall_height_m");
    if (r.wall_height_m < 1.5 || r.wall_height_m > 6) {
      Fail(n["wall_height_m"], "wall_height_m must be in [1.5, 6] m");
    }
    const uint32_t seed =
        static_cast<uint32_t>(std::hash<std::string>{}(r.name));
    r.wall = {"paint", {0.88, 0.87, 0.83}, std::nullopt, seed};
    r.floor = {"carpet", {0.42, 0.4, 0.38}, std::nullopt, seed + 1};
    r.ceiling = {"paint", {0.93, 0.93, 0.92}, std::nullopt, seed + 2};
    if (n["wall"]) r.wall = Texture(n["wall"], r.wall);
    if (n["floor"]) r.floor = Texture(n["floor"], r.floor);
    if (n["ceiling"]) r.ceiling = Texture(n["ceiling"], r.ceiling);
    return r;
  }

  void Scan(const YAML::Node& n, ScanSettings* s) {
    Keys(n, "scan",
         {"move_step_m", "turn_deg", "angle_step_deg", "clearance_m", "start_m",
          "test_step_m", "test_yaw_amplitude_deg", "test_waypoint_spacing_m",
          "frame_rate_hz"});
    auto num = [&](const char* key, double* v, double lo, double hi) {
      if (!n[key]) return;
      *v = Num(n[key], key);
      if (*v < lo || *v > hi) {
        std::ostringstream os;
        os << key << " = " << *v << " violates " << lo << " <= " << key
           << " <= " << hi;
        Fail(n[key], os.str());
      }
    };
    num("move_step_m", &s->move_step_m, 0.05, 5);
    num("turn_deg", &s->turn_deg, 0, 3600);
    num("angle_step_deg", &s->angle_step_deg, 0.5, 360);
    num("clearance_m", &s->clearance_m, 0.1, 2);
    num("test_step_m", &s->test_step_m, 0.005, 2);
    num("test_yaw_amplitude_deg", &s->test_yaw_amplitude_deg, 0, 180);
    num("test_waypoint_spacing_m", &s->test_waypoint_spacing_m, 0.2, 20);
    num("frame_rate_hz", &s->frame_rate_hz, 0.1, 1000);
    if (n["start_m"]) s->start_m = Vec2(n["start_m"], "start_m");
  }

  void Test(const YAML::Node& n, TestChanges* t) {
    Keys(n, "test_changes",
         {"generate", "moved", "removed", "new", "light_gain", "light_tint",
          "lights", "lamps", "ambient", "daylight", "exposure_bias",
          "swapped", "opened"});
    if (n["generate"]) {
      const YAML::Node& g = n["generate"];
      Keys(g, "generate",
           {"seed", "moved_fraction", "removed_fraction", "new_fraction",
            "lights_off_fraction", "lamps", "corner_lamps", "swaps",
            "doors_opened_fraction",
            "lookalike_fraction"});
      TestChanges::Generate& gen = t->generate;
      gen.enabled = true;
      gen.line = Line(g);
      if (g["seed"]) gen.seed = Seed(g["seed"], "seed");
      auto fraction = [&](const char* key, double* v) {
        if (!g[key]) return;
        *v = Num(g[key], key);
        if (*v < 0 || *v > 0.5) {
          Fail(g[key], std::string(key) + " = " + g[key].Scalar() +
                           " violates 0 <= " + key + " <= 0.5");
        }
      };
      fraction("moved_fraction", &gen.moved_fraction);
      fraction("removed_fraction", &gen.removed_fraction);
      fraction("new_fraction", &gen.new_fraction);
      fraction("lookalike_fraction", &gen.lookalike_fraction);
      if (g["lights_off_fraction"]) {
        gen.lights_off_fraction =
            Ranged(g["lights_off_fraction"], "lights_off_fraction", 0, 1);
      }
      if (g["doors_opened_fraction"]) {
        gen.doors_opened_fraction =
            Ranged(g["doors_opened_fraction"], "doors_opened_fraction", 0, 1);
      }
      if (g["corner_lamps"]) {
        try {
          gen.corner_lamps = g["corner_lamps"].as<bool>();
        } catch (const YAML::Exception&) {
          Fail(g["corner_lamps"], "corner_lamps must be true or false");
        }
      }
      if (g["lamps"]) gen.lamps = static_cast<int>(Int(g["lamps"], "lamps", 0, 100));
      if (g["swaps"]) gen.swaps = static_cast<int>(Int(g["swaps"], "swaps", 0, 100));
    }
    if (n["moved"]) {
      for (const auto& m : n["moved"]) {
        Keys(m, "moved entry", {"id", "pose"});
        if (!m["id"] || !m["pose"]) Fail(m, "moved entry needs id and pose");
        t->moved.push_back({Str(m["id"], "id"), Pose(m["pose"]), Line(m)});
      }
    }
    if (n["removed"]) {
      for (const auto& r : n["removed"]) {
        t->removed.push_back(Str(r, "removed id"));
        t->removed_lines.push_back(Line(r));
      }
    }
    if (n["new"]) Objects(n["new"], &t->added);
    if (n["light_gain"]) t->light_gain = Num(n["light_gain"], "light_gain");
    if (n["light_tint"]) t->light_tint = Vec3(n["light_tint"], "light_tint");
    if (n["lights"]) {
      for (const auto& l : n["lights"]) {
        Keys(l, "lights entry", {"index", "intensity", "color_temperature_k"});
        if (!l["index"]) Fail(l, "lights entry needs index (into lights)");
        TestChanges::LightChange c;
        c.line = Line(l);
        c.index = static_cast<int>(Int(l["index"], "index", 0, 100000));
        if (l["intensity"]) c.intensity = Ranged(l["intensity"], "intensity", 0, 10);
        if (l["color_temperature_k"]) {
          c.color_temperature_k = Temperature(l["color_temperature_k"]);
        }
        t->light_changes.push_back(c);
      }
    }
    if (n["lamps"]) {
      for (const auto& l : n["lamps"]) t->lamps.push_back(ParseLight(l, "lamp"));
    }
    if (n["ambient"]) t->ambient = Ranged(n["ambient"], "ambient", 0, 1);
    if (n["daylight"]) t->daylight = Ranged(n["daylight"], "daylight", 0, 10);
    if (n["exposure_bias"]) {
      t->exposure_bias = Ranged(n["exposure_bias"], "exposure_bias", 0.25, 4);
    }
    if (n["swapped"]) {
      for (const auto& w : n["swapped"]) {
        if (!w.IsSequence() || w.size() != 2) {
          Fail(w, "swapped entry must be a pair of object ids [a, b]");
        }
        t->swapped.push_back({Str(w[0], "swapped id"), Str(w[1], "swapped id"),
                              Line(w)});
      }
    }
    if (n["opened"]) {
      for (const auto& o : n["opened"]) {
        Keys(o, "opened entry", {"id", "angle_deg"});
        if (!o["id"]) Fail(o, "opened entry needs id");
        TestChanges::Opening op;
        op.line = Line(o);
        op.id = Str(o["id"], "id");
        if (o["angle_deg"]) op.angle_deg = Ranged(o["angle_deg"], "angle_deg", -120, 120);
        t->opened.push_back(op);
      }
    }
  }

  Place ParseTop(const YAML::Node& root) {
    Keys(root, "place file",
         {"place", "description", "seed", "rooms", "openings", "lights",
          "ambient", "daylight", "objects", "scan", "test_changes",
          "test_variants", "reference"});
    Place p;
    p.file = file_;
    if (!root["place"]) Fail(root, "missing 'place: NAME'");
    p.name = Str(root["place"], "place");
    if (root["description"])
      p.description = Str(root["description"], "description");
    if (root["seed"]) p.seed = Seed(root["seed"], "seed");
    if (!root["rooms"] || !root["rooms"].IsSequence() ||
        root["rooms"].size() == 0) {
      Fail(root, "a place needs at least one room under 'rooms'");
    }
    for (const auto& r : root["rooms"]) p.rooms.push_back(ParseRoom(r));
    if (root["openings"]) {
      for (const auto& o : root["openings"]) {
        Keys(o, "opening", {"center_m", "width_m", "height_m"});
        Opening op;
        op.line = Line(o);
        op.center_m = Vec2(o["center_m"], "center_m");
        if (o["width_m"]) op.width_m = Num(o["width_m"], "width_m");
        if (o["height_m"]) op.height_m = Num(o["height_m"], "height_m");
        p.openings.push_back(op);
      }
    }
    if (root["lights"]) {
      for (const auto& l : root["lights"]) p.lights.push_back(ParseLight(l, "light"));
    }
    if (root["ambient"]) p.ambient = Ranged(root["ambient"], "ambient", 0, 1);
    if (root["daylight"]) p.daylight = Ranged(root["daylight"], "daylight", 0, 10);
    if (root["objects"]) Objects(root["objects"], &p.objects);
    if (root["scan"]) Scan(root["scan"], &p.scan);
    if (root["test_changes"]) Test(root["test_changes"], &p.test);
    if (root["test_variants"]) {
      const YAML::Node& v = root["test_variants"];
      if (!v.IsMap()) Fail(v, "test_variants must be a map of name: test changes");
      for (const auto& kv : v) {
        const std::string name = kv.first.Scalar();
        if (name.empty() ||
            name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") !=
                std::string::npos) {
          Fail(kv.first, "test variant name '" + name +
                             "' must be lower case letters, digits and _");
        }
        Test(kv.second, &p.test_variants[name]);
      }
    }
    if (root["reference"]) {
      for (const auto& kv : root["reference"]) {
        p.reference[kv.first.Scalar()] = Num(kv.second, kv.first.Scalar());
      }
    }
    return p;
  }

 private:
  std::string file_;
};

}  // namespace

StatusOr<Place> ParsePlace(const std::string& yaml_text,
                           const std::string& file,
                           const std::string& variant) {
  Place place;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    Parser parser(file);
    place = parser.ParseTop(root);
  } catch (const ParseError& e) {
    return InvalidArgumentError(e.message);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(file + ":" + std::to_string(e.mark.line + 1) +
                                ": YAML error: " + YamlErrorText(e));
  }
  std::optional<TestChanges> default_changes;  // when a variant is in use
  if (!variant.empty()) {
    auto it = place.test_variants.find(variant);
    if (it == place.test_variants.end()) {
      std::string names;
      for (const auto& [name, changes] : place.test_variants) {
        names += (names.empty() ? "" : ", ") + name;
      }
      return NotFoundError(file + ": no test variant '" + variant + "' (" +
                           (names.empty() ? "the file has none"
                                          : "the file has " + names) +
                           ")");
    }
    default_changes = place.test;
    place.test = it->second;
    place.test_variant = variant;
  }
  // The hand-written file must be valid on its own, every variant too; the
  // generated changes are checked again with the same rules.
  RIR_RETURN_IF_ERROR(ValidatePlace(place));
  // The test phases not in use are checked too (their own generated
  // changes are drawn when one is chosen).
  std::vector<std::pair<std::string, const TestChanges*>> others;
  if (default_changes) others.push_back({"test_changes", &*default_changes});
  for (const auto& [name, changes] : place.test_variants) {
    if (name != place.test_variant) {
      others.push_back({"test variant " + name, &changes});
    }
  }
  for (const auto& [what, changes] : others) {
    Place other = place;
    other.test = *changes;
    RIR_RETURN_IF_ERROR(ValidatePlace(other).WithContext(what));
  }
  if (place.test.generate.enabled) {
    RIR_RETURN_IF_ERROR(GenerateTestChanges(&place));
    RIR_RETURN_IF_ERROR(ValidatePlace(place));
  }
  return place;
}

}  // namespace rir::sim
