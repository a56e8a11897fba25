// GenerateTestChanges: seeded, natural-looking test-phase changes.
#include "plugins/sim/place_gen.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>

#include "plugins/sim/catalogue.h"
#include "plugins/sim/polygon2d.h"

namespace rir::sim {
namespace {

using Eigen::Vector2d;

// mt19937 is specified bit-exactly by the standard; the std::
// distributions are not, so the mapping to numbers is done here.
class Rng {
 public:
  explicit Rng(uint32_t seed) : g_(seed * 2654435761u + 17u) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(g_() >> 5) / 134217728.0;
  }
  size_t Index(size_t n) { return static_cast<size_t>(g_() % n); }
  uint32_t Bits() { return static_cast<uint32_t>(g_()); }

 private:
  std::mt19937 g_;
};

// Where people put new things: books on shelves and tables, not in sinks.
bool SensibleSupport(const std::string& model, const std::string& support) {
  if (model == "book") {
    return support == "shelf" || support == "desk" || support == "table" ||
           support == "coffee_table";
  }
  if (model == "laptop") {
    return support == "desk" || support == "table" || support == "coffee_table";
  }
  if (model == "box") return support != "sink";
  return true;  // mugs, bottles, cans: any support
}

// Furniture people push rather than carry: nudged when moved, never given
// a look-alike.
bool HeavyFurniture(const std::string& model) {
  return model == "sofa" || model == "table" || model == "desk" ||
         model == "coffee_table";
}

constexpr int kTries = 60;             // placements tried per change
constexpr double kDoorKeepOutM = 0.9;  // floor moves keep doors passable

class Generator {
 public:
  Generator(Place* place, std::vector<PlacedObject> test)
      : place_(place), cur_(std::move(test)), rng_(place->test.generate.seed) {}

  Status Run() {
    TestChanges& t = place_->test;
    const TestChanges::Generate& g = t.generate;
    std::set<std::string> carriers, touched;
    for (const PlacedObject& o : cur_) carriers.insert(o.spec.pose.on);
    for (const PlaceObject& o : place_->objects) carriers.insert(o.pose.on);
    for (const auto& m : t.moved) touched.insert(m.id);
    for (const auto& r : t.removed) touched.insert(r);
    for (const auto& w : t.swapped) touched.insert({w.a, w.b});
    for (const auto& o : t.opened) touched.insert(o.id);
    std::vector<std::string> candidates;
    int movable = 0;
    for (const PlaceObject& o : place_->objects) {
      if (!CategoryMovable(o.model)) continue;
      ++movable;
      if (!carriers.count(o.id) && !touched.count(o.id)) {
        candidates.push_back(o.id);
      }
    }
    for (size_t i = candidates.size(); i > 1; --i) {
      std::swap(candidates[i - 1], candidates[rng_.Index(i)]);
    }
    const int want_removed =
        static_cast<int>(std::lround(g.removed_fraction * movable));
    const int want_moved =
        static_cast<int>(std::lround(g.moved_fraction * movable));
    const int want_new =
        static_cast<int>(std::lround(g.new_fraction * place_->objects.size()));
    size_t next = 0;
    while (static_cast<int>(t.removed.size()) < want_removed &&
           next < candidates.size()) {
      const std::string& id = candidates[next++];
      t.removed.push_back(id);
      t.removed_lines.push_back(g.line);
      cur_.erase(cur_.begin() + Find(id));
    }
    while (static_cast<int>(t.moved.size()) < want_moved &&
           next < candidates.size()) {
      TryMove(candidates[next++]);
    }
    int attempts = 0;
    while (static_cast<int>(t.added.size()) < want_new &&
           attempts < 20 * want_new) {
      ++attempts;
      TryAdd();
    }
    // The harder revisit: lights, swaps, doors, look-alikes.
    SwitchLights();
    // Swaps: pairs among the untouched candidates, in their drawn order.
    std::vector<bool> used(candidates.size(), false);
    int swapped = 0;
    for (size_t i = next; i < candidates.size() && swapped < g.swaps; ++i) {
      for (size_t j = i + 1; j < candidates.size() && !used[i]; ++j) {
        if (used[j] || !Swappable(candidates[i], candidates[j])) continue;
        if (TrySwap(candidates[i], candidates[j])) {
          used[i] = used[j] = true;
          ++swapped;
        }
      }
    }
    OpenDoors(touched);
    const int want_lookalikes =
        static_cast<int>(std::lround(g.lookalike_fraction * movable));
    for (int k = 0; k < want_lookalikes; ++k) TryLookalike(k);
    if (static_cast<int>(t.moved.size()) < want_moved ||
        static_cast<int>(t.added.size()) < want_new) {
      return FailedPreconditionError(
          place_->file + ":" + std::to_string(g.line) +
          ": test_changes.generate: found room for " +
          std::to_string(t.moved.size()) + " of " + std::to_string(want_moved) +
          " moved and " + std::to_string(t.added.size()) + " of " +
          std::to_string(want_new) + " new objects; lower the fractions");
    }
    return Status::Ok();
  }

 private:
  size_t Find(const std::string& id) const {
    for (size_t i = 0; i < cur_.size(); ++i) {
      if (cur_[i].spec.id == id) return i;
    }
    return cur_.size();
  }

  // Puts `o` at `pose` in the test layout (z from its support there) and
  // keeps it when it fits; otherwise restores the old state.
  bool PutIfFits(PlacedObject o, const ObjectPose& pose, bool append) {
    double z = pose.z_m.value_or(0.0);
    if (!pose.z_m && !pose.on.empty()) {
      const size_t s = Find(pose.on);
      if (s == cur_.size()) return false;
      const PlacedObject& sup = cur_[s];
      z = sup.world_from_object.translation().z() +
          SupportTopHeight(sup.spec.model, sup.spec.size_m, pose.level);
    }
    o.spec.pose = pose;
    o.world_from_object =
        Eigen::Translation3d(pose.xy_m.x(), pose.xy_m.y(), z) *
        Eigen::AngleAxisd(pose.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ());
    const size_t index = append ? cur_.size() : Find(o.spec.id);
    PlacedObject old;
    if (append) {
      cur_.push_back(o);
    } else {
      old = cur_[index];
      cur_[index] = o;
    }
    if (CheckObjectFits(*place_, Phase::kTest, cur_, index).ok()) return true;
    if (append) {
      cur_.pop_back();
    } else {
      cur_[index] = old;
    }
    return false;
  }

  bool NearDoor(const Vector2d& xy, double radius_m) const {
    for (const Opening& op : place_->openings) {
      if ((op.center_m - xy).norm() < kDoorKeepOutM + radius_m) return true;
    }
    return false;
  }

  // A random free spot on top of support `sup` (shelves: a random board)
  // for an object of footprint radius `r`.
  ObjectPose OnSupport(const PlacedObject& sup, double r, double rel_yaw_deg,
                       bool keep_yaw) {
    ObjectPose p;
    p.on = sup.spec.id;
    const Eigen::Vector3d& s = sup.spec.size_m;
    if (sup.spec.model == "shelf") {
      p.level = static_cast<int>(rng_.Index(ShelfLevels(s)));
    }
    const double hx = std::max(0.0, s.x() / 2 - r - 0.03);
    const double hy = std::max(0.0, s.y() / 2 - r - 0.03);
    const Eigen::Vector3d local(rng_.Uniform(-hx, hx), rng_.Uniform(-hy, hy),
                                0);
    const Eigen::Vector3d w = sup.world_from_object * local;
    p.xy_m = w.head<2>();
    p.yaw_deg =
        sup.spec.pose.yaw_deg + (keep_yaw ? rel_yaw_deg : rng_.Uniform(0, 360));
    return p;
  }

  // Supports of the given model (any support when empty) in the test phase.
  std::vector<size_t> Supports(const std::string& model) const {
    std::vector<size_t> out;
    for (size_t i = 0; i < cur_.size(); ++i) {
      const ModelInfo* info = FindModel(cur_[i].spec.model);
      if (info != nullptr && info->is_support &&
          (model.empty() || cur_[i].spec.model == model)) {
        out.push_back(i);
      }
    }
    return out;
  }

  void TryMove(const std::string& id) {
    const PlacedObject o = cur_[Find(id)];
    const ObjectPose& from = o.spec.pose;
    const double r = 0.5 * std::hypot(o.spec.size_m.x(), o.spec.size_m.y());
    for (int k = 0; k < kTries; ++k) {
      ObjectPose to;
      if (!from.on.empty()) {
        const size_t s0 = Find(from.on);
        if (s0 == cur_.size()) return;  // its support is gone in testing
        const std::vector<size_t> same = Supports(cur_[s0].spec.model);
        const PlacedObject& sup =
            cur_[rng_.Index(2) ? s0 : same[rng_.Index(same.size())]];
        // Things on shelves keep facing out; the rest lie any way round.
        const bool shelf = sup.spec.model == "shelf";
        to =
            OnSupport(sup, r, from.yaw_deg - cur_[s0].spec.pose.yaw_deg, shelf);
        if ((to.xy_m - from.xy_m).norm() < 0.1 && to.level == from.level)
          continue;
      } else {
        // Heavy furniture is nudged; chairs, bins and bags wander more.
        const bool heavy = HeavyFurniture(o.spec.model);
        const double a = rng_.Uniform(0, 2 * M_PI);
        const double d =
            heavy ? rng_.Uniform(0.15, 0.3) : rng_.Uniform(0.15, 0.6);
        const double turn = heavy ? 10 : 40;
        to = from;
        to.xy_m += d * Vector2d(std::cos(a), std::sin(a));
        to.yaw_deg += rng_.Uniform(-turn, turn);
        if (NearDoor(to.xy_m, r)) continue;
      }
      if (PutIfFits(o, to, false)) {
        place_->test.moved.push_back({id, to, place_->test.generate.line});
        return;
      }
    }
  }

  void TryAdd() {
    static const char* kOnSupport[] = {"mug",  "bottle", "can",
                                       "book", "box",    "laptop"};
    static const char* kOnFloor[] = {"backpack", "bin", "box", "plant"};
    const bool floor = rng_.Index(10) < 3;
    const std::string model =
        floor ? kOnFloor[rng_.Index(4)] : kOnSupport[rng_.Index(6)];
    const ModelInfo* info = FindModel(model);
    PlacedObject o;
    o.spec.id =
        "new_" + model + "_" + std::to_string(place_->test.added.size());
    o.spec.model = model;
    o.spec.size_m = info->default_size_m;
    if (model == "box" && !floor) o.spec.size_m = {0.16, 0.22, 0.12};
    o.spec.line = place_->test.generate.line;
    // Unseen looks: colours and seeds drawn here, not from any id hash.
    for (size_t s = 0; s < info->slot_recipes.size(); ++s) {
      TextureSpec t;
      t.recipe = info->slot_recipes[s];
      t.color = {rng_.Uniform(0.1, 0.9), rng_.Uniform(0.1, 0.9),
                 rng_.Uniform(0.1, 0.9)};
      t.seed = 0x40000000u | (rng_.Bits() & 0x3fffffffu);
      o.spec.textures.push_back(t);
    }
    auto parts = BuildModel(model, o.spec.size_m);
    if (!parts.ok()) return;
    o.parts = *parts;
    o.status = "new";
    const double r = 0.5 * std::hypot(o.spec.size_m.x(), o.spec.size_m.y());
    for (int k = 0; k < kTries; ++k) {
      ObjectPose to;
      if (floor) {
        const Room& room = place_->rooms[rng_.Index(place_->rooms.size())];
        Eigen::AlignedBox2d box;
        for (const auto& p : room.polygon_m) box.extend(p);
        to.xy_m = {rng_.Uniform(box.min().x(), box.max().x()),
                   rng_.Uniform(box.min().y(), box.max().y())};
        to.yaw_deg = rng_.Uniform(0, 360);
        if (NearDoor(to.xy_m, r)) continue;
      } else {
        std::vector<size_t> sups;
        for (size_t i : Supports("")) {
          if (SensibleSupport(model, cur_[i].spec.model)) sups.push_back(i);
        }
        if (sups.empty()) return;
        to = OnSupport(cur_[sups[rng_.Index(sups.size())]], r, 0, false);
      }
      if (PutIfFits(o, to, true)) {
        o.spec.pose = to;
        place_->test.added.push_back(o.spec);
        return;
      }
    }
  }

  // Switches off round(lights_off_fraction x lights) of the place's lights
  // and turns on `lamps` warm lamps at 1.2-1.6 m in random rooms.
  void SwitchLights() {
    TestChanges& t = place_->test;
    const TestChanges::Generate& g = t.generate;
    const int lights = static_cast<int>(PlaceLights(*place_).size());
    std::vector<int> order(static_cast<size_t>(lights));
    for (int i = 0; i < lights; ++i) order[static_cast<size_t>(i)] = i;
    for (size_t i = order.size(); i > 1; --i) {
      std::swap(order[i - 1], order[rng_.Index(i)]);
    }
    const int off =
        static_cast<int>(std::lround(g.lights_off_fraction * lights));
    for (int i = 0; i < off; ++i) {
      t.light_changes.push_back(
          {order[static_cast<size_t>(i)], 0.0, std::nullopt, g.line});
    }
    // Floor lamps stand in corners, 0.5 m inside along the line to the
    // room's centroid: `lamps` in drawn corners of drawn rooms, and with
    // corner_lamps one in every corner, 1.4 m up, 0.8, 2700 K (the light
    // then depends on the place, not on the seed).
    auto add_lamp = [&](const Room& room, size_t corner_index, bool drawn) {
      Vector2d centroid = Vector2d::Zero();
      for (const auto& p : room.polygon_m) centroid += p;
      centroid /= static_cast<double>(room.polygon_m.size());
      const Vector2d& corner = room.polygon_m[corner_index];
      const Vector2d xy = corner + 0.5 * (centroid - corner).normalized();
      if (!InPolygon(room.polygon_m, xy)) return false;
      Light lamp;
      lamp.position_m = {xy.x(), xy.y(), drawn ? rng_.Uniform(1.2, 1.6) : 1.4};
      lamp.intensity = drawn ? rng_.Uniform(0.6, 1.0) : 0.8;
      lamp.color_temperature_k = drawn ? rng_.Uniform(2400, 3200) : 2700;
      lamp.line = g.line;
      t.lamps.push_back(lamp);
      return true;
    };
    for (int k = 0; k < g.lamps; ++k) {
      const Room& room = place_->rooms[rng_.Index(place_->rooms.size())];
      for (int tries = 0; tries < kTries; ++tries) {
        if (add_lamp(room, rng_.Index(room.polygon_m.size()), true)) break;
      }
    }
    if (g.corner_lamps) {
      for (const Room& room : place_->rooms) {
        for (size_t c = 0; c < room.polygon_m.size(); ++c) {
          add_lamp(room, c, false);
        }
      }
    }
  }

  // Small things on supports that can stand where the other stood: two of
  // one model (same size: only their look tells them apart), or two of
  // mug, bottle, can and box, at least 10 cm apart.
  bool Swappable(const std::string& a, const std::string& b) const {
    const size_t ia = Find(a), ib = Find(b);
    if (ia == cur_.size() || ib == cur_.size()) return false;
    const PlaceObject& sa = cur_[ia].spec;
    const PlaceObject& sb = cur_[ib].spec;
    if (sa.pose.on.empty() || sb.pose.on.empty()) return false;
    if ((sa.pose.xy_m - sb.pose.xy_m).norm() < 0.1) return false;
    static const std::set<std::string> kSmall = {"mug", "bottle", "can", "box"};
    return sa.model == sb.model ||
           (kSmall.count(sa.model) && kSmall.count(sb.model));
  }

  // Exchanges the places of `a` and `b` when each fits where the other
  // stood.
  bool TrySwap(const std::string& a, const std::string& b) {
    const PlacedObject oa = cur_[Find(a)], ob = cur_[Find(b)];
    const ObjectPose pa = oa.spec.pose, pb = ob.spec.pose;
    // Out of the way first, so that neither collides with the other.
    cur_[Find(a)].world_from_object.translation().z() = 1000.0;
    if (!PutIfFits(ob, pa, false)) {
      cur_[Find(a)] = oa;
      return false;
    }
    if (!PutIfFits(oa, pb, false)) {
      cur_[Find(b)] = ob;
      cur_[Find(a)] = oa;
      return false;
    }
    place_->test.swapped.push_back({a, b, place_->test.generate.line});
    return true;
  }

  // Opens round(doors_opened_fraction x doors) doors by 60-100 deg, either
  // way round, when the opened leaf hits nothing.
  void OpenDoors(const std::set<std::string>& touched) {
    const TestChanges::Generate& g = place_->test.generate;
    std::vector<std::string> doors;
    for (const PlaceObject& o : place_->objects) {
      if (o.model == "door" && !touched.count(o.id)) doors.push_back(o.id);
    }
    const int want = static_cast<int>(std::lround(
        g.doors_opened_fraction * static_cast<double>(doors.size())));
    int opened = 0;
    for (const std::string& id : doors) {
      if (opened >= want) break;
      const PlaceObject* door = place_->FindObject(id);
      for (int k = 0; k < 4; ++k) {
        const double angle =
            rng_.Uniform(60, 100) * (rng_.Index(2) ? 1.0 : -1.0);
        if (PutIfFits(cur_[Find(id)], OpenedDoorPose(*door, angle), false)) {
          place_->test.opened.push_back({id, angle, g.line});
          ++opened;
          break;
        }
      }
    }
  }

  // A new object that looks like a known one (twin_of: same model, size
  // and textures): where a removed object stood (the first ones), else on
  // the support of its original, or beside it on the floor.
  void TryLookalike(int k) {
    std::vector<size_t> originals;
    for (size_t i = 0; i < cur_.size(); ++i) {
      const PlacedObject& o = cur_[i];
      if (o.status == "new" || !CategoryMovable(o.spec.model)) continue;
      if (HeavyFurniture(o.spec.model)) continue;
      originals.push_back(i);
    }
    if (originals.empty()) return;
    const TestChanges& t = place_->test;
    for (int tries = 0; tries < kTries; ++tries) {
      PlacedObject o = cur_[originals[rng_.Index(originals.size())]];
      const std::string original = o.spec.id;
      o.spec.id = "new_" + o.spec.model + "_like_" + std::to_string(k);
      o.spec.twin_of = original;
      o.spec.line = t.generate.line;
      o.status = "new";
      const double r = 0.5 * std::hypot(o.spec.size_m.x(), o.spec.size_m.y());
      ObjectPose to = o.spec.pose;
      const size_t removed = static_cast<size_t>(k);
      if (removed < t.removed.size() && tries < kTries / 2) {
        // Only where it would have stood itself: on the floor, or on a
        // support of the model its original stands on.
        const PlaceObject* gone = place_->FindObject(t.removed[removed]);
        if (gone == nullptr || gone->pose.on.empty() != to.on.empty()) continue;
        if (!to.on.empty()) {
          const PlaceObject* a = place_->FindObject(gone->pose.on);
          const PlaceObject* b = place_->FindObject(to.on);
          if (a == nullptr || b == nullptr || a->model != b->model) continue;
        }
        to = gone->pose;
      } else if (!to.on.empty()) {
        const size_t s0 = Find(to.on);
        if (s0 == cur_.size()) continue;
        to = OnSupport(cur_[s0], r, 0, false);
      } else {
        const double a = rng_.Uniform(0, 2 * M_PI);
        to.xy_m += rng_.Uniform(2 * r, 2 * r + 0.4) *
                   Vector2d(std::cos(a), std::sin(a));
        to.yaw_deg += rng_.Uniform(-40, 40);
        if (NearDoor(to.xy_m, r)) continue;
      }
      if (PutIfFits(o, to, true)) {
        o.spec.pose = to;
        place_->test.added.push_back(o.spec);
        return;
      }
    }
  }

  Place* place_;
  std::vector<PlacedObject> cur_;
  Rng rng_;
};

}  // namespace

Status GenerateTestChanges(Place* place) {
  if (!place->test.generate.enabled) return Status::Ok();
  RIR_ASSIGN_OR_RETURN(std::vector<PlacedObject> test,
                       LayOut(*place, Phase::kTest));
  Generator gen(place, std::move(test));
  return gen.Run();
}

}  // namespace rir::sim
