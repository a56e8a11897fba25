// The harder test-change knobs (docs/places.md, "Difficulty"): a light
// switched off darkens what it lit, an opened door moves its pixels and
// shows the wall behind, a swapped pair swaps labels, colour temperature,
// and the generator's draws are the same for the same seed.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "plugins/annotation/test_scene.h"
#include "plugins/sim/place.h"
#include "plugins/sim/rasterizer.h"
#include "plugins/sim/scene.h"
#include "plugins/sim/test_shares.h"

namespace rir::sim {
namespace {

// One 4 m x 2.4 m room, two ceiling lights, a door on the south wall, a
// table with a mug and a can, a shelf with two books.
std::string Room(const std::string& test_changes) {
  return R"(place: knobs
rooms:
  - name: r
    polygon_m: [[0, 0], [4, 0], [4, 2.4], [0, 2.4]]
    wall_height_m: 2.5
lights:
  - {position_m: [1.0, 1.2, 2.4], intensity: 1.0}
  - {position_m: [3.0, 1.2, 2.4], intensity: 1.0}
objects:
  - {id: door, model: door, pose: {xy_m: [2.0, 0.02], yaw_deg: 90}}
  - {id: table, model: table, size_m: [0.7, 1.0, 0.74], pose: {xy_m: [0.6, 1.7]}}
  - {id: mug, model: mug, pose: {xy_m: [0.6, 1.45], on: table}}
  - {id: can, model: can, pose: {xy_m: [0.6, 1.95], on: table}}
  - {id: shelf, model: shelf, size_m: [0.35, 0.9, 1.6], pose: {xy_m: [3.8, 1.2], yaw_deg: 180}}
  - {id: book1, model: book, pose: {xy_m: [3.8, 1.0], yaw_deg: 180, on: shelf, level: 1}}
  - {id: book2, model: book, pose: {xy_m: [3.8, 1.4], yaw_deg: 180, on: shelf, level: 2}}
test_changes:
)" + test_changes;
}

Camera SmallCamera() {
  Camera c;
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 140;
  c.cx = 79.5;
  c.cy = 59.5;
  return c;
}

using annotation::testing::LookAt;

RenderOutput RenderPhase(const Place& place, Phase phase, const Rigid3d& pose) {
  StatusOr<Scene> scene = BuildScene(place, phase);
  EXPECT_TRUE(scene.ok()) << scene.status();
  Lighting lighting;
  lighting.ambient = scene->ambient;
  RenderOutput out;
  Render(*scene, SmallCamera(), pose, lighting, &out);
  return out;
}

Place Parse(const std::string& test_changes) {
  StatusOr<Place> place = ParsePlace(Room(test_changes), "knobs.yaml");
  EXPECT_TRUE(place.ok()) << place.status();
  return place.ok() ? *place : Place();
}

double MeanLuminance(const cv::Mat& bgr) {
  const cv::Scalar m = cv::mean(bgr);
  return 0.114 * m[0] + 0.587 * m[1] + 0.299 * m[2];
}

int32_t IdOf(const Place& place, const std::string& id) {
  for (size_t i = 0; i < place.objects.size(); ++i) {
    if (place.objects[i].id == id) {
      return StructureInstanceCount(place) + 1 + static_cast<int32_t>(i);
    }
  }
  return -1;
}

TEST(TestChangesTest, LightOffDarkensWhatItLit) {
  const Place place = Parse("  lights: [{index: 0, intensity: 0}]\n");
  // The floor below each light, from the room's middle.
  const Rigid3d under_off = LookAt({2.0, 1.2, 1.6}, {1.0, 1.2, 0});
  const Rigid3d under_on = LookAt({2.0, 1.2, 1.6}, {3.0, 1.2, 0});
  const double off_train =
      MeanLuminance(RenderPhase(place, Phase::kTrain, under_off).color);
  const double off_test =
      MeanLuminance(RenderPhase(place, Phase::kTest, under_off).color);
  const double on_train =
      MeanLuminance(RenderPhase(place, Phase::kTrain, under_on).color);
  const double on_test =
      MeanLuminance(RenderPhase(place, Phase::kTest, under_on).color);
  EXPECT_LT(off_test, 0.7 * off_train) << off_test << " vs " << off_train;
  // Where the other light still shines, it stays much brighter.
  EXPECT_GT(on_test / on_train, off_test / off_train + 0.08);
}

TEST(TestChangesTest, WarmLampAndAmbientChangeTheColour) {
  const Place place = Parse(
      "  ambient: 0.2\n"
      "  lights: [{index: 0, intensity: 0}, {index: 1, intensity: 0}]\n"
      "  lamps: [{position_m: [2.0, 1.6, 1.5], intensity: 1.0, "
      "color_temperature_k: 2700}]\n");
  const Rigid3d view = LookAt({2.0, 0.6, 1.4}, {2.0, 2.4, 1.2});  // north wall
  const cv::Scalar train =
      cv::mean(RenderPhase(place, Phase::kTrain, view).color);
  const cv::Scalar test =
      cv::mean(RenderPhase(place, Phase::kTest, view).color);
  // Warm light: red over blue grows (BGR order).
  EXPECT_GT(test[2] / test[0], 1.3 * train[2] / train[0]);
  const Eigen::Vector3d warm = LightColorRgb(2700);
  EXPECT_GT(warm.x(), warm.y());
  EXPECT_GT(warm.y(), warm.z());
  EXPECT_NEAR(0.2126 * warm.x() + 0.7152 * warm.y() + 0.0722 * warm.z(), 1.0,
              1e-9);
  EXPECT_TRUE(LightColorRgb(6500).isApprox(Eigen::Vector3d::Ones(), 1e-9));
  // A light index that is not a light names the line.
  StatusOr<Place> bad =
      ParsePlace(Room("  lights: [{index: 5, intensity: 0}]\n"), "knobs.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().ToString().find("knobs.yaml:"), std::string::npos);
  EXPECT_NE(bad.status().ToString().find("index 5"), std::string::npos);
}

TEST(TestChangesTest, OpenedDoorMovesItsPixels) {
  const Place place = Parse("  opened: [{id: door, angle_deg: 90}]\n");
  const int32_t door = IdOf(place, "door");
  const Rigid3d view = LookAt({2.0, 1.8, 1.2}, {2.0, 0.0, 1.0});
  const RenderOutput train = RenderPhase(place, Phase::kTrain, view);
  const RenderOutput test = RenderPhase(place, Phase::kTest, view);
  const cv::Mat a = train.instance == door, b = test.instance == door;
  const int both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
  EXPECT_GT(cv::countNonZero(a), 2000);
  EXPECT_GT(cv::countNonZero(b), 100);  // the leaf, now edge-on
  EXPECT_LT(static_cast<double>(both) / either, 0.3);
  // Where the door was, the wall behind it shows.
  const int32_t centre = test.instance.at<int32_t>(60, 80);
  EXPECT_GT(centre, 0);
  EXPECT_LE(centre, StructureInstanceCount(place));
  // Only doors open.
  StatusOr<Place> bad =
      ParsePlace(Room("  opened: [{id: table}]\n"), "knobs.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().ToString().find("not a door"), std::string::npos);
}

TEST(TestChangesTest, SwappedPairSwapsLabels) {
  const Place place = Parse("  swapped: [[mug, can]]\n");
  const int32_t mug = IdOf(place, "mug"), can = IdOf(place, "can");
  // Looking down at where the mug stood in training.
  const Rigid3d at_mug = LookAt({1.2, 1.45, 1.3}, {0.6, 1.45, 0.78});
  const Rigid3d at_can = LookAt({1.2, 1.95, 1.3}, {0.6, 1.95, 0.78});
  auto count = [](const RenderOutput& r, int32_t id) {
    return cv::countNonZero(r.instance == id);
  };
  const RenderOutput train_mug = RenderPhase(place, Phase::kTrain, at_mug);
  const RenderOutput test_mug = RenderPhase(place, Phase::kTest, at_mug);
  const RenderOutput train_can = RenderPhase(place, Phase::kTrain, at_can);
  const RenderOutput test_can = RenderPhase(place, Phase::kTest, at_can);
  EXPECT_GT(count(train_mug, mug), 100);
  EXPECT_GT(count(test_mug, can), 100);
  EXPECT_GT(count(train_can, can), 100);
  EXPECT_GT(count(test_can, mug), 100);
  StatusOr<Scene> scene = BuildScene(place, Phase::kTest);
  ASSERT_TRUE(scene.ok());
  EXPECT_EQ(scene->instances.Find(mug)->status, "moved");
  // One change per object.
  StatusOr<Place> bad = ParsePlace(
      Room("  removed: [mug]\n  swapped: [[mug, can]]\n"), "knobs.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().ToString().find("already removed"), std::string::npos);
}

std::string Summary(const Place& p) {
  std::string s;
  for (const auto& c : p.test.light_changes)
    s += "off" + std::to_string(c.index) + ";";
  for (const auto& l : p.test.lamps) {
    s += "lamp" + std::to_string(l.position_m.x()) + "," +
         std::to_string(l.color_temperature_k) + ";";
  }
  for (const auto& w : p.test.swapped) s += "swap" + w.a + "-" + w.b + ";";
  for (const auto& o : p.test.opened)
    s += "open" + std::to_string(o.angle_deg) + ";";
  for (const auto& n : p.test.added) s += "+" + n.id + ":" + n.twin_of + ";";
  for (const auto& m : p.test.moved) s += m.id + ";";
  return s;
}

TEST(TestChangesTest, GeneratedKnobsAreDeterministicPerSeed) {
  auto with_seed = [](int seed) {
    return "  generate: {seed: " + std::to_string(seed) +
           ", moved_fraction: 0, removed_fraction: 0.25, new_fraction: 0, "
           "lights_off_fraction: 0.5, lamps: 2, swaps: 1, "
           "doors_opened_fraction: 1, lookalike_fraction: 0.25}\n";
  };
  const Place a = Parse(with_seed(5)), b = Parse(with_seed(5));
  EXPECT_EQ(Summary(a), Summary(b));
  EXPECT_EQ(a.test.light_changes.size(), 1u);  // half of two lights
  EXPECT_EQ(a.test.lamps.size(), 2u);
  EXPECT_EQ(a.test.opened.size(), 1u);
  int lookalikes = 0;
  for (const PlaceObject& n : a.test.added) lookalikes += !n.twin_of.empty();
  EXPECT_EQ(lookalikes, 1);  // round(0.25 x 4 movable)
  std::string all;
  for (int seed = 6; seed < 10; ++seed)
    all += Summary(Parse(with_seed(seed))) + "|";
  EXPECT_EQ(all.find(Summary(a) + "|"), std::string::npos) << all;
}

}  // namespace
}  // namespace rir::sim

namespace rir::sim {
namespace {

TEST(TestChangesTest, VariantsSelectAnotherTestPhase) {
  const std::string text = Room(
      "  lights: [{index: 0, intensity: 0}]\n"
      "  swapped: [[mug, can]]\n"
      "test_variants:\n"
      "  mild:\n"
      "    removed: [book2]\n");
  StatusOr<Place> hard = ParsePlace(text, "knobs.yaml");
  StatusOr<Place> mild = ParsePlace(text, "knobs.yaml", "mild");
  ASSERT_TRUE(hard.ok()) << hard.status();
  ASSERT_TRUE(mild.ok()) << mild.status();
  EXPECT_EQ(hard->test.swapped.size(), 1u);
  EXPECT_TRUE(mild->test.swapped.empty());
  EXPECT_TRUE(mild->test.light_changes.empty());
  EXPECT_EQ(mild->test.removed, std::vector<std::string>{"book2"});
  EXPECT_EQ(mild->test_variant, "mild");
  StatusOr<Place> unknown = ParsePlace(text, "knobs.yaml", "hard");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().ToString().find("no test variant 'hard'"),
            std::string::npos);
  EXPECT_NE(unknown.status().ToString().find("mild"), std::string::npos);
  // A variant is validated even when it is not the one in use.
  StatusOr<Place> bad = ParsePlace(
      Room(
          "  removed: [book1]\ntest_variants:\n  mild:\n    removed: [nope]\n"),
      "knobs.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().ToString().find("nope"), std::string::npos);
  // So is the default test phase when a variant is in use.
  StatusOr<Place> bad_default = ParsePlace(
      Room(
          "  removed: [nope]\ntest_variants:\n  mild:\n    removed: [book1]\n"),
      "knobs.yaml", "mild");
  ASSERT_FALSE(bad_default.ok());
  EXPECT_NE(bad_default.status().ToString().find("test_changes"),
            std::string::npos);
  EXPECT_NE(bad_default.status().ToString().find("nope"), std::string::npos);
}

}  // namespace
}  // namespace rir::sim

namespace rir::sim {
namespace {

// The shares on the knobs room: the same lights give no relit pixel, every
// light off but a warm lamp relights most static pixels; moved objects
// count as moved whatever the light.
TEST(TestChangesTest, SharesCountRelitStaticPixels) {
  SimOptions opt;
  opt.stride = 15;
  opt.threads = 1;
  opt.rig.width = 80;
  opt.rig.height = 60;
  const Place same = Parse("  swapped: [[mug, can]]\n");
  const Place night = Parse(
      "  swapped: [[mug, can]]\n"
      "  ambient: 0.1\n"
      "  lights: [{index: 0, intensity: 0}, {index: 1, intensity: 0}]\n"
      "  lamps: [{position_m: [0.4, 0.4, 1.4], intensity: 1.0, "
      "color_temperature_k: 2700}]\n");
  StatusOr<PixelShares> a = MeasureTestShares(same, opt, 40);
  StatusOr<PixelShares> b = MeasureTestShares(night, opt, 40);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_GT(a->frames, 0);
  EXPECT_EQ(a->frames, b->frames);
  EXPECT_EQ(a->relit, 0);
  EXPECT_GT(a->static_unmovable, 0);
  EXPECT_GT(b->relit, b->total() / 4) << SharesRow("night", *b);
  // Same geometry and path: the same pixels, split differently.
  EXPECT_EQ(a->total(), b->total());
  EXPECT_EQ(a->moved, b->moved);
  EXPECT_EQ(SharesRow("x", PixelShares()).rfind("| x | 0.0 |", 0), 0u);
}

}  // namespace
}  // namespace rir::sim
