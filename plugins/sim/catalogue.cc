#include "plugins/sim/catalogue.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace rir::sim {
namespace {

using Eigen::Vector3d;
using Shape = Part::Shape;

// Builders work in fractions of the model size so that one recipe scales to
// every size a place asks for.
class PartList {
 public:
  explicit PartList(const Vector3d& size) : s_(size) {}
  // Box with centre c and extent e, both in metres of the object frame.
  void Box(const Vector3d& c, const Vector3d& e, int slot = 0,
           double pitch_rad = 0) {
    Add(Shape::kBox, c, e, slot, pitch_rad);
  }
  void Cyl(const Vector3d& c, const Vector3d& e, int slot = 0) {
    Add(Shape::kCylinder, c, e, slot, 0);
  }
  const Vector3d& s() const { return s_; }
  std::vector<Part> parts;

 private:
  void Add(Shape shape, const Vector3d& c, const Vector3d& e, int slot,
           double pitch_rad) {
    Part p;
    p.shape = shape;
    p.size_m = e.cwiseMax(1e-3);
    p.object_from_part.translation() = c;
    p.object_from_part.linear() =
        Eigen::AngleAxisd(pitch_rad, Vector3d::UnitY()).toRotationMatrix();
    p.material_slot = slot;
    parts.push_back(p);
  }
  Vector3d s_;
};

void Legs(PartList& l, double height, double thick, int slot) {
  const Vector3d& s = l.s();
  for (int i = 0; i < 4; ++i) {
    const double x = (i & 1 ? 0.5 : -0.5) * (s.x() - thick);
    const double y = (i & 2 ? 0.5 : -0.5) * (s.y() - thick);
    l.Box({x, y, height / 2}, {thick, thick, height}, slot);
  }
}

void BuildInto(const std::string& m, PartList& l) {
  const Vector3d& s = l.s();
  const double sx = s.x(), sy = s.y(), sz = s.z();
  if (m == "cabinet" || m == "counter" || m == "sink") {
    const bool worktop = m != "cabinet";
    const double top = worktop ? 0.04 : 0.0;
    const double body = sz - top;
    l.Box({-0.01, 0, body / 2}, {sx - 0.02, sy, body}, 0);
    const int doors = std::max(1, static_cast<int>(std::round(sy / 0.5)));
    for (int d = 0; d < doors; ++d) {
      const double w = sy / doors;
      const double y = -sy / 2 + w * (d + 0.5);
      l.Box({sx / 2 - 0.01, y, body / 2 + 0.02},
            {0.02, w - 0.01, body - 0.1}, 1);
      l.Box({sx / 2 + 0.01, y + w * 0.35, body * 0.75}, {0.02, 0.02, 0.12}, 2);
    }
    if (worktop) l.Box({0.01, 0, sz - top / 2}, {sx + 0.02, sy, top}, 2);
    if (m == "sink") {
      l.Box({0, 0, sz + 0.001}, {sx * 0.5, std::min(0.5, sy * 0.6), 0.002}, 1);
      l.Cyl({-sx * 0.35, 0, sz + 0.15}, {0.03, 0.03, 0.3}, 1);
      l.Box({-sx * 0.2, 0, sz + 0.29}, {0.28, 0.025, 0.025}, 1);
    }
  } else if (m == "shelf") {
    const double t = 0.02;
    l.Box({0, sy / 2 - t / 2, sz / 2}, {sx, t, sz}, 0);
    l.Box({0, -sy / 2 + t / 2, sz / 2}, {sx, t, sz}, 0);
    l.Box({-sx / 2 + 0.005, 0, sz / 2}, {0.01, sy - 2 * t, sz}, 1);
    const int n = ShelfLevels(s);
    for (int i = 0; i < n; ++i) {
      const double z = SupportTopHeight(m, s, i) - t / 2;
      l.Box({0, 0, z}, {sx, sy - 2 * t, t}, 0);
    }
    l.Box({0, 0, sz - t / 2}, {sx, sy, t}, 0);
  } else if (m == "fridge") {
    l.Box({0, 0, sz / 2}, {sx, sy, sz}, 0);
    l.Box({sx / 2 + 0.002, 0, sz * 0.68}, {0.004, sy, 0.01}, 1);
    l.Box({sx / 2 + 0.02, sy * 0.4, sz * 0.8}, {0.03, 0.03, 0.3}, 2);
    l.Box({sx / 2 + 0.02, sy * 0.4, sz * 0.45}, {0.03, 0.03, 0.3}, 2);
  } else if (m == "whiteboard" || m == "picture") {
    l.Box({0, 0, sz / 2}, {sx, sy, sz}, 1);  // frame
    l.Box({sx / 2, 0, sz / 2}, {0.004, sy * 0.94, sz * 0.92}, 0);
  } else if (m == "window") {
    l.Box({0, 0, sz / 2}, {sx, sy, sz}, 1);
    l.Box({sx / 2, 0, sz / 2}, {0.004, sy * 0.9, sz * 0.9}, 0);
    l.Box({sx / 2 + 0.01, 0, sz / 2}, {0.02, 0.04, sz * 0.9}, 1);
  } else if (m == "door") {
    l.Box({0, 0, sz / 2}, {sx, sy, sz}, 0);
    l.Box({sx / 2 + 0.03, sy * 0.38, sz * 0.48}, {0.06, 0.12, 0.025}, 1);
  } else if (m == "wall") {
    l.Box({0, 0, sz / 2}, {sx, sy, sz}, 0);
  } else if (m == "table" || m == "coffee_table") {
    const double top = m == "table" ? 0.035 : 0.05;
    l.Box({0, 0, sz - top / 2}, {sx, sy, top}, 0);
    Legs(l, sz - top, m == "table" ? 0.05 : 0.06, 1);
  } else if (m == "desk") {
    l.Box({0, 0, sz - 0.015}, {sx, sy, 0.03}, 0);
    l.Box({0, sy / 2 - 0.22, (sz - 0.03) / 2}, {sx - 0.04, 0.4, sz - 0.03}, 1);
    l.Box({0, -sy / 2 + 0.02, (sz - 0.03) / 2}, {sx - 0.04, 0.03, sz - 0.03},
          1);
    l.Box({-sx / 2 + 0.03, -0.1, sz * 0.6}, {0.02, sy - 0.5, sz * 0.5}, 1);
  } else if (m == "chair") {
    const double seat = sz * 0.5;
    Legs(l, seat - 0.04, 0.035, 1);
    l.Box({0, 0, seat - 0.02}, {sx, sy, 0.05}, 0);
    l.Box({-sx / 2 + 0.03, 0, (seat + sz) / 2}, {0.05, sy, sz - seat}, 0,
          -0.12);
  } else if (m == "sofa") {
    l.Box({0, 0, 0.22}, {sx, sy, 0.3}, 0);
    l.Box({0.05, 0, 0.42}, {sx - 0.1, sy - 0.4, 0.12}, 1);
    l.Box({-sx / 2 + 0.1, 0, sz * 0.6}, {0.2, sy, sz * 0.8}, 0);
    l.Box({0, sy / 2 - 0.1, 0.3}, {sx, 0.2, 0.6}, 0);
    l.Box({0, -sy / 2 + 0.1, 0.3}, {sx, 0.2, 0.6}, 0);
    Legs(l, 0.07, 0.05, 2);
  } else if (m == "monitor") {
    l.Box({-sx * 0.2, 0, 0.01}, {sx * 0.6, std::min(sy, 0.25), 0.02}, 1);
    l.Box({-sx * 0.3, 0, sz * 0.25}, {0.02, 0.05, sz * 0.5}, 1);
    l.Box({0, 0, sz * 0.62}, {0.03, sy, sz * 0.76}, 1);
    l.Box({0.016, 0, sz * 0.62}, {0.002, sy * 0.94, sz * 0.7}, 0);
  } else if (m == "keyboard" || m == "book" || m == "box") {
    l.Box({0, 0, sz / 2}, {sx, sy, sz}, 0);
    if (m == "book") l.Box({0, -sy / 2 + 0.003, sz / 2}, {sx, 0.006, sz}, 1);
  } else if (m == "laptop") {
    l.Box({0, 0, 0.01}, {sx, sy, 0.02}, 1);
    l.Box({0.02, 0, 0.0205}, {sx * 0.45, sy * 0.9, 0.001}, 0);
    const double lid = sx;
    l.Box({-sx / 2 + 0.1 * lid * 0.5, 0, 0.02 + lid * 0.49},
          {0.012, sy, lid}, 1, -0.2);
    l.Box({-sx / 2 + 0.1 * lid * 0.5 + 0.007, 0, 0.02 + lid * 0.49},
          {0.002, sy * 0.9, lid * 0.85}, 2, -0.2);
  } else if (m == "mug" || m == "can" || m == "bin") {
    l.Cyl({0, 0, sz / 2}, {sx, sy, sz}, 0);
    if (m == "mug") l.Box({sx / 2 + 0.012, 0, sz / 2}, {0.025, 0.012, sz * 0.6}, 0);
  } else if (m == "bottle") {
    l.Cyl({0, 0, sz * 0.35}, {sx, sy, sz * 0.7}, 0);
    l.Cyl({0, 0, sz * 0.8}, {sx * 0.6, sy * 0.6, sz * 0.3}, 0);
    l.Cyl({0, 0, sz * 0.97}, {sx * 0.35, sy * 0.35, sz * 0.06}, 1);
  } else if (m == "backpack") {
    l.Box({-sx * 0.1, 0, sz * 0.5}, {sx * 0.8, sy, sz}, 0);
    l.Box({sx * 0.35, 0, sz * 0.3}, {sx * 0.3, sy * 0.8, sz * 0.45}, 1);
  } else if (m == "plant") {
    l.Cyl({0, 0, sz * 0.15}, {sx * 0.6, sy * 0.6, sz * 0.3}, 1);
    l.Cyl({0, 0, sz * 0.45}, {sx * 0.8, sy * 0.8, sz * 0.3}, 0);
    l.Cyl({0, 0, sz * 0.75}, {sx, sy, sz * 0.3}, 0);
    l.Cyl({0, 0, sz * 0.95}, {sx * 0.5, sy * 0.5, sz * 0.1}, 0);
  } else if (m == "lamp") {
    l.Cyl({0, 0, 0.015}, {sx * 0.6, sy * 0.6, 0.03}, 1);
    l.Cyl({0, 0, sz * 0.4}, {0.03, 0.03, sz * 0.8}, 1);
    l.Cyl({0, 0, sz * 0.87}, {sx, sy, sz * 0.26}, 0);
  }
}

const std::map<std::string, bool>& MovableTable() {
  static const auto* table = new std::map<std::string, bool>{
      {"wall", false},     {"floor", false},    {"ceiling", false},
      {"door", false},     {"window", false},   {"cabinet", false},
      {"counter", false},  {"shelf", false},    {"fridge", false},
      {"sink", false},     {"whiteboard", false}, {"picture", false},
      {"table", true},     {"desk", true},      {"chair", true},
      {"sofa", true},      {"coffee_table", true}, {"monitor", true},
      {"keyboard", true},  {"laptop", true},    {"mug", true},
      {"bottle", true},    {"can", true},       {"book", true},
      {"box", true},       {"backpack", true},  {"bin", true},
      {"plant", true},     {"lamp", true}};
  return *table;
}

ModelInfo M(std::string name, Vector3d size, std::vector<std::string> recipes,
            std::vector<Vector3d> colors, bool wall = false,
            bool support = false) {
  ModelInfo info;
  info.name = std::move(name);
  info.default_size_m = size;
  info.slot_recipes = std::move(recipes);
  info.slot_colors = std::move(colors);
  info.wall_mounted = wall;
  info.is_support = support;
  return info;
}

}  // namespace

const std::vector<ModelInfo>& Catalogue() {
  static const auto* models = [] {
    const Vector3d white(0.9, 0.9, 0.88), grey(0.5, 0.5, 0.52),
        dark(0.12, 0.12, 0.13), wood(0.6, 0.42, 0.25), steel(0.7, 0.7, 0.72);
    auto* v = new std::vector<ModelInfo>{
        M("backpack", {0.2, 0.32, 0.45}, {"fabric", "fabric"},
          {{0.15, 0.25, 0.5}, {0.5, 0.1, 0.1}}),
        M("bin", {0.3, 0.3, 0.4}, {"plastic"}, {grey}),
        M("book", {0.16, 0.03, 0.23}, {"print", "paint"}, {{0.6, 0.2, 0.2}, white}),
        M("bottle", {0.07, 0.07, 0.25}, {"print", "plastic"},
          {{0.2, 0.5, 0.3}, white}),
        M("box", {0.3, 0.4, 0.25}, {"print"}, {{0.65, 0.5, 0.35}}),
        M("cabinet", {0.5, 1.0, 0.9}, {"paint", "wood", "metal"},
          {white, wood, steel}, false, true),
        M("can", {0.066, 0.066, 0.12}, {"print"}, {{0.8, 0.1, 0.1}}),
        M("chair", {0.5, 0.48, 0.9}, {"fabric", "metal"},
          {{0.2, 0.25, 0.45}, dark}),
        M("coffee_table", {0.6, 1.1, 0.42}, {"wood", "metal"}, {wood, dark},
          false, true),
        M("counter", {0.6, 1.5, 0.92}, {"paint", "wood", "granite"},
          {white, wood, grey}, false, true),
        M("desk", {0.75, 1.5, 0.74}, {"wood", "paint"}, {wood, grey}, false,
          true),
        M("door", {0.04, 0.9, 2.05}, {"wood", "metal"}, {wood, steel}, true),
        M("fridge", {0.7, 0.7, 1.8}, {"metal", "paint", "metal"},
          {white, dark, steel}),
        M("keyboard", {0.15, 0.45, 0.03}, {"keys"}, {dark}),
        M("lamp", {0.35, 0.35, 1.6}, {"fabric", "metal"},
          {{0.95, 0.9, 0.75}, dark}),
        M("laptop", {0.24, 0.34, 0.25}, {"keys", "metal", "screen"},
          {dark, steel, dark}),
        M("monitor", {0.2, 0.55, 0.5}, {"screen", "plastic"}, {dark, dark}),
        M("mug", {0.085, 0.085, 0.1}, {"print"}, {white}),
        M("picture", {0.03, 0.6, 0.45}, {"print", "wood"}, {grey, wood}, true),
        M("plant", {0.4, 0.4, 0.9}, {"leaves", "plastic"},
          {{0.15, 0.4, 0.12}, {0.55, 0.3, 0.2}}),
        M("shelf", {0.35, 0.9, 1.8}, {"wood", "paint"}, {wood, white}, false,
          true),
        M("sink", {0.6, 1.0, 0.92}, {"paint", "metal", "granite"},
          {white, steel, grey}, false, true),
        M("sofa", {0.9, 2.0, 0.85}, {"fabric", "fabric", "wood"},
          {{0.45, 0.2, 0.15}, {0.5, 0.25, 0.2}, dark}),
        M("table", {0.8, 1.4, 0.74}, {"wood", "metal"}, {wood, dark}, false,
          true),
        M("wall", {0.1, 1.0, 2.6}, {"paint"}, {white}),
        M("whiteboard", {0.03, 1.8, 1.2}, {"board", "metal"}, {white, steel},
          true),
        M("window", {0.06, 1.2, 1.2}, {"glass", "paint"}, {{0.5, 0.6, 0.7}, white},
          true),
    };
    return v;
  }();
  return *models;
}

const ModelInfo* FindModel(const std::string& name) {
  for (const ModelInfo& m : Catalogue()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::string ModelNames() {
  std::string out;
  for (const ModelInfo& m : Catalogue()) {
    if (!out.empty()) out += ", ";
    out += m.name;
  }
  return out;
}

bool CategoryMovable(const std::string& category) {
  auto it = MovableTable().find(category);
  return it == MovableTable().end() ? true : it->second;
}

const std::vector<std::string>& CategoryNames() {
  static const auto* names = [] {
    auto* v = new std::vector<std::string>;
    for (const auto& [name, movable] : MovableTable()) v->push_back(name);
    return v;
  }();
  return *names;
}

int CategoryId(const std::string& category) {
  const auto& names = CategoryNames();
  auto it = std::find(names.begin(), names.end(), category);
  return it == names.end() ? 0 : static_cast<int>(it - names.begin()) + 1;
}

int ShelfLevels(const Vector3d& size_m) {
  // One board every ~0.35 m, the first a little above the floor.
  return std::max(1, static_cast<int>((size_m.z() - 0.1) / 0.35));
}

double SupportTopHeight(const std::string& name, const Vector3d& size_m,
                        int level) {
  if (name == "shelf" && level >= 0) {
    const int n = ShelfLevels(size_m);
    const double pitch = (size_m.z() - 0.1) / n;
    return 0.1 + std::min(level, n - 1) * pitch;
  }
  if (name == "sink") return size_m.z();
  return size_m.z();
}

StatusOr<std::vector<Part>> BuildModel(const std::string& name,
                                       const Vector3d& size_m) {
  if (FindModel(name) == nullptr) {
    return NotFoundError("unknown model '" + name +
                         "' (known models: " + ModelNames() + ")");
  }
  if ((size_m.array() <= 0).any()) {
    return InvalidArgumentError("model '" + name +
                                "': every size must be > 0 m");
  }
  PartList list(size_m);
  BuildInto(name, list);
  return list.parts;
}

}  // namespace rir::sim
