// GenerateTestChanges: seeded, natural-looking test-phase changes.
#include "plugins/sim/place_gen.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>

#include "plugins/sim/catalogue.h"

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
        const bool heavy = o.spec.model == "sofa" || o.spec.model == "table" ||
                           o.spec.model == "desk" ||
                           o.spec.model == "coffee_table";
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
