// The four benchmark places (kitchen, office, tea area, meeting place)
// checked geometrically, nothing rendered: paths collision-free against the
// objects themselves (not the free-space grid that made them), doors
// crossed, test changes as the issue lists them, sensible supports, twins.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "plugins/sim/catalogue.h"
#include "plugins/sim/path.h"
#include "plugins/sim/place.h"
#include "plugins/sim/polygon2d.h"
#include "plugins/sim/scene.h"

namespace rir::sim {
namespace {

using Eigen::Vector2d;

constexpr double kRobotRadiusM = 0.2;  // base radius the paths must keep
constexpr double kRigTopM = 1.5;       // parts above this do not block

int RoomOf(const Place& place, const Vector2d& p) {
  for (size_t r = 0; r < place.rooms.size(); ++r) {
    if (InPolygon(place.rooms[r].polygon_m, p)) return static_cast<int>(r);
  }
  return -1;
}

// Why the robot at p would touch something ("" when it is clear).
std::string Collision(const Place& place,
                      const std::vector<PlacedObject>& objects,
                      const Vector2d& p) {
  if (RoomOf(place, p) < 0) return "outside every room";
  for (const Room& r : place.rooms) {
    for (size_t i = 0; i < r.polygon_m.size(); ++i) {
      const Vector2d a = r.polygon_m[i];
      const Vector2d b = r.polygon_m[(i + 1) % r.polygon_m.size()];
      if (SegmentDistance(p, a, b) >= kRobotRadiusM) continue;
      bool in_door = false;
      for (const Opening& op : place.openings) {
        if (SegmentDistance(op.center_m, a, b) < 0.05 &&
            (p - op.center_m).norm() < op.width_m / 2 - kRobotRadiusM + 0.3) {
          in_door = true;
        }
      }
      if (!in_door) return "wall of room " + r.name;
    }
  }
  for (const PlacedObject& o : objects) {
    if ((o.world_from_object.translation().head<2>() - p).norm() >
        o.spec.size_m.norm() + kRobotRadiusM) {
      continue;
    }
    for (const Part& part : o.parts) {
      const WorldBox b = PartBox(o, part);
      const Eigen::Vector3d c = b.world_from_box.translation();
      const Eigen::Matrix3d rot = b.world_from_box.linear();
      if (c.z() - rot.row(2).cwiseAbs().dot(b.half_m.transpose()) > kRigTopM) {
        continue;
      }
      const Eigen::Vector3d local =
          rot.transpose() * (Eigen::Vector3d(p.x(), p.y(), c.z()) - c);
      const double dx = std::max(0.0, std::abs(local.x()) - b.half_m.x());
      const double dy = std::max(0.0, std::abs(local.y()) - b.half_m.y());
      if (std::hypot(dx, dy) < kRobotRadiusM) return "object " + o.spec.id;
    }
  }
  return "";
}

struct Loaded {
  Place place;
  std::vector<PlacedObject> train, test;
  ScanPath train_path, test_path;
};

// Loads a built-in place and its two paths once per test binary.
const Loaded* Load(const std::string& name) {
  static std::map<std::string, Loaded> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return &it->second;
  auto path = ResolvePlacePath(name);
  if (!path.ok()) return nullptr;
  auto place = LoadPlace(*path);
  EXPECT_TRUE(place.ok()) << place.status();
  if (!place.ok()) return nullptr;
  Loaded l;
  l.place = *place;
  l.train = LayOut(l.place, Phase::kTrain).value();
  l.test = LayOut(l.place, Phase::kTest).value();
  FreeSpace free_train(l.place, l.train, l.place.scan.clearance_m);
  FreeSpace free_test(l.place, l.test, l.place.scan.clearance_m);
  l.train_path = TrainingPath(l.place, free_train).value();
  l.test_path = TestPath(l.place, free_test, l.place.seed).value();
  return &cache.emplace(name, std::move(l)).first->second;
}

class BenchmarkPlaceTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    loaded_ = Load(GetParam());
    if (loaded_ == nullptr) GTEST_SKIP() << "no place " << GetParam();
  }
  const Loaded* loaded_ = nullptr;
};

TEST_P(BenchmarkPlaceTest, TrainingPathMovesTurnsAndKeepsClear) {
  const Loaded& l = *loaded_;
  const ScanPath& s = l.train_path;
  ASSERT_GT(s.stops.size(), 10u);
  for (size_t i = 1; i < s.route.size(); ++i) {
    const Vector2d d = s.route[i] - s.route[i - 1];
    ASSERT_NEAR(d.norm(), 0.3, 1e-9) << "route step " << i;
    ASSERT_TRUE(std::abs(d.x()) < 1e-9 || std::abs(d.y()) < 1e-9);
    for (int k = 0; k <= 6; ++k) {
      const Vector2d p = s.route[i - 1] + d * (k / 6.0);
      const std::string hit = Collision(l.place, l.train, p);
      ASSERT_EQ(hit, "") << "route step " << i << " at (" << p.x() << ", "
                         << p.y() << ")";
    }
  }
  std::map<int, std::vector<double>> yaw_of_stop;
  for (size_t f = 0; f < s.frames.size(); ++f) {
    yaw_of_stop[s.stop_of_frame[f]].push_back(s.frames[f].yaw_rad);
  }
  ASSERT_EQ(yaw_of_stop.size(), s.stops.size());
  for (const auto& [stop, yaws] : yaw_of_stop) {
    EXPECT_NEAR(yaws.size() * s.angle_step_deg, 720.0, 1e-6) << "stop " << stop;
    for (size_t k = 1; k < yaws.size(); ++k) {
      const double step = std::remainder(yaws[k] - yaws[k - 1], 2 * M_PI);
      EXPECT_NEAR(step * 180 / M_PI, s.angle_step_deg, 1e-6);
    }
  }
}

TEST_P(BenchmarkPlaceTest, PathsReachEveryRoomThroughTheDoors) {
  const Loaded& l = *loaded_;
  std::vector<int> stops(l.place.rooms.size(), 0),
      test(l.place.rooms.size(), 0);
  for (const Vector2d& p : l.train_path.stops) ++stops[RoomOf(l.place, p)];
  for (const Pose2d& f : l.test_path.frames)
    ++test[RoomOf(l.place, {f.x_m, f.y_m})];
  for (size_t r = 0; r < l.place.rooms.size(); ++r) {
    EXPECT_GE(stops[r], 10) << l.place.rooms[r].name;
    EXPECT_GE(test[r], 30) << l.place.rooms[r].name;
  }
  // Every opening is crossed by a 0.3 m move of the training route.
  for (const Opening& op : l.place.openings) {
    bool crossed = false;
    const auto& route = l.train_path.route;
    for (size_t i = 1; i < route.size() && !crossed; ++i) {
      const Vector2d mid = (route[i] + route[i - 1]) / 2;
      crossed = RoomOf(l.place, route[i]) != RoomOf(l.place, route[i - 1]) &&
                (mid - op.center_m).norm() < op.width_m / 2;
    }
    EXPECT_TRUE(crossed) << "opening at " << op.center_m.transpose();
  }
}

TEST_P(BenchmarkPlaceTest, TestPathKeepsClear) {
  const Loaded& l = *loaded_;
  const auto& frames = l.test_path.frames;
  ASSERT_GT(frames.size(), 100u);
  for (size_t f = 0; f < frames.size(); ++f) {
    const Vector2d p(frames[f].x_m, frames[f].y_m);
    ASSERT_EQ(Collision(l.place, l.test, p), "")
        << "test frame " << f << " at (" << p.x() << ", " << p.y() << ")";
    if (f > 0) {
      ASSERT_LT((p - Vector2d(frames[f - 1].x_m, frames[f - 1].y_m)).norm(),
                0.1);
    }
  }
}

// Footprint distance between two objects' parts (xy, boxes as rectangles),
// approximated by sampling the boundary of a's parts.
double FootprintGap(const PlacedObject& a, const PlacedObject& b) {
  double best = 1e9;
  for (const Part& pa : a.parts) {
    const WorldBox ba = PartBox(a, pa);
    for (int k = 0; k < 40; ++k) {
      const double t = k / 40.0 * 4;
      const int side = static_cast<int>(t);
      const double u = 2 * (t - side) - 1;
      const Eigen::Vector3d local =
          side == 0   ? Eigen::Vector3d(ba.half_m.x(), u * ba.half_m.y(), 0)
          : side == 1 ? Eigen::Vector3d(-ba.half_m.x(), u * ba.half_m.y(), 0)
          : side == 2 ? Eigen::Vector3d(u * ba.half_m.x(), ba.half_m.y(), 0)
                      : Eigen::Vector3d(u * ba.half_m.x(), -ba.half_m.y(), 0);
      const Eigen::Vector3d w = ba.world_from_box * local;
      for (const Part& pb : b.parts) {
        const WorldBox bb = PartBox(b, pb);
        const Eigen::Vector3d q = bb.world_from_box.inverse() * w;
        const double dx = std::max(0.0, std::abs(q.x()) - bb.half_m.x());
        const double dy = std::max(0.0, std::abs(q.y()) - bb.half_m.y());
        best = std::min(best, std::hypot(dx, dy));
      }
    }
  }
  return best;
}

const PlacedObject* Find(const std::vector<PlacedObject>& v,
                         const std::string& id) {
  for (const PlacedObject& o : v) {
    if (o.spec.id == id) return &o;
  }
  return nullptr;
}

TEST_P(BenchmarkPlaceTest, TestChangesAsTheIssueLists) {
  const Loaded& l = *loaded_;
  const Place& p = l.place;
  int movable = 0;
  for (const PlaceObject& o : p.objects) movable += CategoryMovable(o.model);
  const double n = static_cast<double>(p.objects.size());
  // About 20 % moved, 5 % removed, new 5-10 % of the count.
  EXPECT_GE(p.test.moved.size(), 0.15 * movable);
  EXPECT_LE(p.test.moved.size(), 0.25 * movable);
  EXPECT_GE(p.test.removed.size(), 0.03 * movable);
  EXPECT_LE(p.test.removed.size(), 0.08 * movable);
  // Look-alikes (twin_of a training object) come on top of the new ones.
  size_t lookalikes = 0;
  for (const PlaceObject& o : p.test.added) lookalikes += !o.twin_of.empty();
  const size_t unseen = p.test.added.size() - lookalikes;
  EXPECT_GE(unseen, 0.05 * n);
  EXPECT_LE(unseen, 0.10 * n);
  EXPECT_EQ(lookalikes, static_cast<size_t>(std::lround(
                            p.test.generate.lookalike_fraction * movable)));
  for (const auto& m : p.test.moved) {
    const PlaceObject* o = p.FindObject(m.id);
    ASSERT_NE(o, nullptr);
    EXPECT_TRUE(CategoryMovable(o->model)) << m.id;
    const PlacedObject* before = Find(l.train, m.id);
    const PlacedObject* after = Find(l.test, m.id);
    ASSERT_TRUE(before && after) << m.id;
    const double moved_m = (after->world_from_object.translation() -
                            before->world_from_object.translation())
                               .norm();
    EXPECT_GT(moved_m, 0.05) << m.id << " hardly moved";
  }
  for (const std::string& id : p.test.removed) {
    EXPECT_TRUE(CategoryMovable(p.FindObject(id)->model)) << id;
    EXPECT_EQ(Find(l.test, id), nullptr) << id;
  }
  // New objects: never in training, and a look no training object has
  // (look-alikes: their original's look).
  for (const PlaceObject& o : p.test.added) {
    EXPECT_EQ(Find(l.train, o.id), nullptr) << o.id;
    if (!o.twin_of.empty()) {
      const PlacedObject* original = Find(l.train, o.twin_of);
      const PlacedObject* placed = Find(l.test, o.id);
      ASSERT_TRUE(original != nullptr && placed != nullptr) << o.id;
      EXPECT_EQ(placed->spec.model, original->spec.model) << o.id;
      EXPECT_EQ(placed->spec.textures[0].seed, original->spec.textures[0].seed)
          << o.id;
      continue;
    }
    for (const PlacedObject& t : l.train) {
      if (t.spec.model != o.model) continue;
      EXPECT_FALSE(t.spec.textures[0].seed == o.textures[0].seed &&
                   t.spec.textures[0].color == o.textures[0].color)
          << o.id << " looks like " << t.spec.id;
    }
  }
  // One new object stands where a removed one stood.
  bool replaced = false;
  for (const PlaceObject& o : p.test.added) {
    for (const std::string& id : p.test.removed) {
      replaced |= (p.FindObject(id)->pose.xy_m - o.pose.xy_m).norm() < 0.05;
    }
  }
  EXPECT_TRUE(replaced);
  // One moved object was an occluder: in training it stood within 5 cm of
  // a fixed (unmovable) object, and it moved farther than its own
  // footprint's diagonal, so what it hid is in view in testing.
  bool occluder = false;
  for (const auto& m : p.test.moved) {
    const PlacedObject* before = Find(l.train, m.id);
    const PlacedObject* after = Find(l.test, m.id);
    const Eigen::Vector3d& size = before->spec.size_m;
    if ((after->world_from_object.translation() -
         before->world_from_object.translation())
            .norm() < std::hypot(size.x(), size.y())) {
      continue;
    }
    for (const PlacedObject& fixed : l.train) {
      if (!CategoryMovable(fixed.spec.model) && fixed.spec.id != m.id &&
          FootprintGap(*before, fixed) < 0.05) {
        occluder = true;
      }
    }
  }
  EXPECT_TRUE(occluder);
}

// Small things stand on sensible supports, in both phases.
TEST_P(BenchmarkPlaceTest, ObjectsSitOnSensibleSupports) {
  const std::map<std::string, std::set<std::string>> allowed = {
      {"mug",
       {"desk", "table", "counter", "coffee_table", "sink", "cabinet",
        "shelf"}},
      {"bottle",
       {"desk", "table", "counter", "coffee_table", "sink", "cabinet",
        "shelf"}},
      {"can",
       {"desk", "table", "counter", "coffee_table", "sink", "cabinet",
        "shelf"}},
      {"keyboard", {"desk", "counter", "table"}},
      {"monitor", {"desk", "counter", "cabinet"}},
      {"laptop", {"desk", "table", "coffee_table", "counter"}},
      {"book", {"shelf", "desk", "table", "coffee_table"}}};
  for (const auto* phase : {&loaded_->train, &loaded_->test}) {
    for (const PlacedObject& o : *phase) {
      auto it = allowed.find(o.spec.model);
      if (it == allowed.end()) continue;
      ASSERT_FALSE(o.spec.pose.on.empty())
          << o.spec.id << " stands on the floor";
      const PlacedObject* sup = Find(*phase, o.spec.pose.on);
      ASSERT_NE(sup, nullptr) << o.spec.id;
      EXPECT_TRUE(it->second.count(sup->spec.model))
          << o.spec.id << " (" << o.spec.model << ") on a " << sup->spec.model;
      // Its footprint centre lies over the support's top.
      const Eigen::Vector3d local =
          sup->world_from_object.inverse() * o.world_from_object.translation();
      EXPECT_LE(std::abs(local.x()), sup->spec.size_m.x() / 2) << o.spec.id;
      EXPECT_LE(std::abs(local.y()), sup->spec.size_m.y() / 2) << o.spec.id;
    }
  }
}

// The numbers docs/places.md quotes (printed, and bounded by Table 1).
TEST_P(BenchmarkPlaceTest, Summary) {
  const Loaded& l = *loaded_;
  int movable = 0;
  for (const PlaceObject& o : l.place.objects)
    movable += CategoryMovable(o.model);
  std::printf(
      "| %s | %.1f m² | %zu (%d movable) | %zu moved, %zu removed, %zu new | "
      "%zu stops x %.2f° | %zu | %zu |\n",
      l.place.name.c_str(), l.place.FloorAreaM2(), l.place.objects.size(),
      movable, l.place.test.moved.size(), l.place.test.removed.size(),
      l.place.test.added.size(), l.train_path.stops.size(),
      l.train_path.angle_step_deg, l.train_path.frames.size(),
      l.test_path.frames.size());
  size_t lookalikes = 0;
  for (const PlaceObject& o : l.place.test.added) lookalikes += !o.twin_of.empty();
  std::printf(
      "  test changes: %zu swapped pairs, %zu opened doors, %zu look-alikes, "
      "%zu lights off, %zu lamps\n",
      l.place.test.swapped.size(), l.place.test.opened.size(), lookalikes,
      l.place.test.light_changes.size(), l.place.test.lamps.size());
  // Paper Table 1: train and test rig frames.
  const std::map<std::string, std::pair<double, double>> table1 = {
      {"kitchen", {432, 339}},
      {"office", {637, 415}},
      {"tea_area", {21407, 6779}},
      {"meeting_place", {24059, 7001}}};
  const auto& [train, test] = table1.at(GetParam());
  EXPECT_NEAR(l.train_path.frames.size(), train, 0.25 * train);
  EXPECT_NEAR(l.test_path.frames.size(), test, 0.25 * test);
}

TEST(OfficeTest, TwinsAreIdenticalAndOthersDiffer) {
  const Loaded* l = Load("office");
  if (l == nullptr) GTEST_SKIP() << "no office place";
  auto same = [&](const std::string& a, const std::string& b) {
    const PlacedObject* x = Find(l->train, a);
    const PlacedObject* y = Find(l->train, b);
    EXPECT_TRUE(x && y) << a << " " << b;
    if (!x || !y) return false;
    bool equal = x->spec.model == y->spec.model &&
                 x->spec.size_m == y->spec.size_m &&
                 x->spec.textures.size() == y->spec.textures.size();
    for (size_t s = 0; equal && s < x->spec.textures.size(); ++s) {
      const TextureSpec& tx = x->spec.textures[s];
      const TextureSpec& ty = y->spec.textures[s];
      equal =
          tx.recipe == ty.recipe && tx.color == ty.color && tx.seed == ty.seed;
    }
    return equal;
  };
  for (const char* c : {"chair_2", "chair_3", "chair_4"})
    EXPECT_TRUE(same("chair_1", c)) << c;
  EXPECT_TRUE(same("monitor_1", "monitor_2"));
  EXPECT_TRUE(same("desk_1", "desk_2"));
  EXPECT_FALSE(same("mug_1", "mug_2"));
  EXPECT_FALSE(same("book_1", "book_6"));
  EXPECT_FALSE(same("laptop_1", "laptop_2"));
}

INSTANTIATE_TEST_SUITE_P(Paper, BenchmarkPlaceTest,
                         ::testing::Values("kitchen", "office", "tea_area",
                                           "meeting_place"));

}  // namespace
}  // namespace rir::sim
