// Place files: parsing, the validation errors (with the line), and the
// built-in places against the paper's Table 1.
#include "plugins/sim/place.h"

#include <gtest/gtest.h>

#include "plugins/sim/catalogue.h"
#include "plugins/sim/path.h"
#include "plugins/sim/scene.h"

namespace rir::sim {
namespace {

const char* kGood = R"(place: t
rooms:
  - name: r
    polygon_m: [[0, 0], [3, 0], [3, 3], [0, 3]]
objects:
  - {id: desk, model: desk, pose: {xy_m: [1, 1]}}
  - {id: mug, model: mug, pose: {xy_m: [1.2, 1.1], on: desk}}
)";

TEST(PlaceTest, ParsesAndPutsObjectsOnSupports) {
  auto place = ParsePlace(kGood, "good.yaml");
  ASSERT_TRUE(place.ok()) << place.status();
  EXPECT_NEAR(place->FloorAreaM2(), 9.0, 1e-9);
  auto objects = LayOut(*place, Phase::kTrain);
  ASSERT_TRUE(objects.ok()) << objects.status();
  ASSERT_EQ(objects->size(), 2u);
  EXPECT_NEAR((*objects)[1].world_from_object.translation().z(),
              FindModel("desk")->default_size_m.z(), 1e-9);
}

// Replaces `from` by `to` in the good file and returns the error message.
std::string ErrorOf(const std::string& from, const std::string& to) {
  std::string text = kGood;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  auto place = ParsePlace(text, "bad.yaml");
  EXPECT_FALSE(place.ok());
  return place.ok() ? "" : place.status().message();
}

TEST(PlaceTest, UnknownModelNamesLineAndModels) {
  const std::string e = ErrorOf("model: mug", "model: teapot");
  EXPECT_NE(e.find("bad.yaml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown model 'teapot'"), std::string::npos) << e;
  EXPECT_NE(e.find("chair"), std::string::npos) << e;  // the list of models
}

TEST(PlaceTest, ObjectOutsideEveryRoom) {
  const std::string e = ErrorOf("xy_m: [1, 1]", "xy_m: [4.5, 1]");
  EXPECT_NE(e.find("bad.yaml:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("outside every room"), std::string::npos) << e;
}

TEST(PlaceTest, OverlappingObjects) {
  const std::string e = ErrorOf("on: desk}", "z_m: 0.72}");
  EXPECT_NE(e.find("bad.yaml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("overlap"), std::string::npos) << e;
  EXPECT_NE(e.find("'desk' (line 6)"), std::string::npos) << e;
}

TEST(PlaceTest, SelfIntersectingRoom) {
  const std::string e = ErrorOf("[[0, 0], [3, 0], [3, 3], [0, 3]]",
                                "[[0, 0], [3, 3], [3, 0], [0, 3]]");
  EXPECT_NE(e.find("bad.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("self-intersects"), std::string::npos) << e;
}

TEST(PlaceTest, OtherErrorsNameTheLine) {
  EXPECT_NE(ErrorOf("on: desk", "on: shelf").find("bad.yaml:7:"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf("pose: {xy_m: [1, 1]}", "pose: {xy_m: [1]}").find("bad.yaml:6:"),
      std::string::npos);
  EXPECT_NE(ErrorOf("id: mug,", "id: desk,").find("used twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf("polygon_m:", "polygon:").find("unknown key 'polygon'"),
            std::string::npos);
}

// Integers are checked before their conversion (undefined behaviour out of
// range; found by fuzz/place_fuzz.cc), and NaN or infinity is no number:
// every range check would let NaN through.
TEST(PlaceTest, OutOfRangeIntegersAndNonFiniteNumbersNameTheLine) {
  std::string e = ErrorOf("place: t\n", "place: t\nseed: 6.6e115\n");
  EXPECT_NE(e.find("bad.yaml:2: seed must be an integer in [0, 4294967295]"),
            std::string::npos)
      << e;
  e = ErrorOf("place: t\n", "place: t\nseed: -1\n");
  EXPECT_NE(e.find("bad.yaml:2: seed must be an integer"), std::string::npos)
      << e;
  e = ErrorOf("on: desk}", "on: desk, level: 1e40}");
  EXPECT_NE(e.find("bad.yaml:7: level must be an integer in [-1, 100]"),
            std::string::npos)
      << e;
  e = ErrorOf("polygon_m: [[0, 0], [3, 0], [3, 3], [0, 3]]",
              "polygon_m: [[0, 0], [3, 0], [3, 3], [0, 3]]\n"
              "    wall_height_m: .nan");
  EXPECT_NE(e.find("bad.yaml:5: wall_height_m must be a finite number"),
            std::string::npos)
      << e;
}

TEST(PlaceTest, HugeGroupRepeatIsRefused) {
  const std::string e = ErrorOf(
      "  - {id: desk, model: desk, pose: {xy_m: [1, 1]}}\n",
      "  - {group: g, repeat: [100000, 100000], objects: [{id: desk, model: "
      "desk, pose: {xy_m: [1, 1]}}]}\n");
  EXPECT_NE(e.find("bad.yaml:6: repeat must be an integer in [0, 100]"),
            std::string::npos)
      << e;
}

TEST(PlaceTest, GroupsRenameSupportsAndTwinsPerCopy) {
  const char* text = R"(place: g
rooms:
  - name: r
    polygon_m: [[0, 0], [6, 0], [6, 3], [0, 3]]
objects:
  - group: t
    repeat: [2, 1]
    spacing_m: [3, 0]
    origin_m: [1.5, 1.5]
    objects:
      - {id: table, model: table, size_m: [0.8, 0.8, 0.74], pose: {xy_m: [0, 0]}}
      - {id: a, model: chair, pose: {xy_m: [-0.7, 0], yaw_deg: 0}}
      - {id: b, model: chair, twin_of: a, pose: {xy_m: [0.7, 0], yaw_deg: 180}}
      - {id: mug, model: mug, pose: {xy_m: [0.1, 0.1], on: table}}
)";
  auto place = ParsePlace(text, "g.yaml");
  ASSERT_TRUE(place.ok()) << place.status();
  ASSERT_EQ(place->objects.size(), 8u);
  EXPECT_EQ(place->FindObject("t.b_1_0")->twin_of, "t.a_1_0");
  EXPECT_EQ(place->FindObject("t.mug_1_0")->pose.on, "t.table_1_0");
  EXPECT_NEAR(place->FindObject("t.mug_1_0")->pose.xy_m.x(), 4.6, 1e-9);
  auto objects = LayOut(*place, Phase::kTrain);
  ASSERT_TRUE(objects.ok()) << objects.status();
  auto seed = [&](const std::string& id) {
    for (const PlacedObject& o : *objects) {
      if (o.spec.id == id) return o.spec.textures[0].seed;
    }
    return 0u;
  };
  EXPECT_EQ(seed("t.a_0_0"), seed("t.b_0_0"));
  EXPECT_EQ(seed("t.a_1_0"), seed("t.b_1_0"));
  EXPECT_NE(seed("t.a_0_0"), seed("t.a_1_0"));
}

TEST(PlaceTest, CategoryTable) {
  EXPECT_FALSE(CategoryMovable("wall"));
  EXPECT_FALSE(CategoryMovable("counter"));
  EXPECT_TRUE(CategoryMovable("chair"));
  EXPECT_TRUE(CategoryMovable("mug"));
  for (const char* m :
       {"wall",   "door",         "window",     "cabinet",  "counter",  "shelf",
        "fridge", "sink",         "whiteboard", "table",    "desk",     "chair",
        "sofa",   "coffee_table", "monitor",    "keyboard", "laptop",   "mug",
        "bottle", "can",          "book",       "box",      "backpack", "bin",
        "plant",  "lamp",         "picture"}) {
    auto parts = BuildModel(m, FindModel(m)->default_size_m);
    ASSERT_TRUE(parts.ok()) << m;
    EXPECT_FALSE(parts->empty()) << m;
  }
}

struct Table1 {
  const char* place;
  double area_m2;  // paper: square feet * 0.0929
  int objects, train_frames, test_frames;
};

class BuiltinPlaceTest : public ::testing::TestWithParam<Table1> {};

// Floor area and object count within 10 % of Table 1, frame counts of the
// path generator within 25 % (nothing is rendered).
TEST_P(BuiltinPlaceTest, MatchesTable1) {
  const Table1& ref = GetParam();
  auto path = ResolvePlacePath(ref.place);
  if (!path.ok()) GTEST_SKIP() << path.status();
  auto place = LoadPlace(path.value());
  ASSERT_TRUE(place.ok()) << place.status();
  EXPECT_NEAR(place->FloorAreaM2(), ref.area_m2, 0.10 * ref.area_m2);
  EXPECT_NEAR(static_cast<double>(place->objects.size()), ref.objects,
              0.10 * ref.objects);
  for (Phase phase : {Phase::kTrain, Phase::kTest}) {
    auto objects = LayOut(*place, phase);
    ASSERT_TRUE(objects.ok()) << objects.status();
    FreeSpace free(*place, *objects, place->scan.clearance_m);
    auto scan = phase == Phase::kTrain ? TrainingPath(*place, free)
                                       : TestPath(*place, free, place->seed);
    ASSERT_TRUE(scan.ok()) << scan.status();
    const int want =
        phase == Phase::kTrain ? ref.train_frames : ref.test_frames;
    EXPECT_NEAR(static_cast<double>(scan->frames.size()), want, 0.25 * want)
        << ref.place << " " << PhaseName(phase);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Paper, BuiltinPlaceTest,
    ::testing::Values(Table1{"kitchen", 110 * 0.0929, 29, 432, 339},
                      Table1{"office", 180 * 0.0929, 40, 637, 415},
                      Table1{"tea_area", 1870 * 0.0929, 329, 21407, 6779},
                      Table1{"meeting_place", 1530 * 0.0929, 82, 24059, 7001}),
    [](const auto& info) { return std::string(info.param.place); });

TEST(PlaceTest, TestChangesOfBuiltinPlaces) {
  for (const std::string& name : BuiltinPlaceNames()) {
    auto path = ResolvePlacePath(name);
    if (!path.ok()) continue;
    auto place = LoadPlace(path.value());
    ASSERT_TRUE(place.ok()) << place.status();
    int movable = 0;
    for (const auto& o : place->objects) movable += CategoryMovable(o.model);
    EXPECT_GE(place->test.moved.size(), 1u) << name;
    EXPECT_GE(place->test.removed.size(), 1u) << name;
    EXPECT_GE(place->test.added.size(), 1u) << name;
    EXPECT_LE(place->test.moved.size(), static_cast<size_t>(movable)) << name;
  }
}

}  // namespace
}  // namespace rir::sim
