// The seeded test-change generator on a synthetic office floor with known
// contents: counts, what may be touched, natural moves, unseen looks,
// determinism and the error when the fractions cannot be met.
#include "plugins/sim/place_gen.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "plugins/sim/catalogue.h"
#include "plugins/sim/place.h"

namespace rir::sim {
namespace {

// 3 x 2 desks with a chair, a mug, a bottle and a book each (30 objects,
// all movable), plus a shelf with four books (unmovable shelf).
std::string Floor(const std::string& generate) {
  return R"(place: gen
rooms:
  - name: r
    polygon_m: [[0, 0], [8, 0], [8, 6], [0, 6]]
objects:
  - group: d
    repeat: [3, 2]
    spacing_m: [2.5, 2.6]
    origin_m: [1.5, 1.2]
    objects:
      - {id: desk, model: desk, pose: {xy_m: [0, 0]}}
      - {id: chair, model: chair, pose: {xy_m: [0.8, 0], yaw_deg: 180}}
      - {id: mug, model: mug, pose: {xy_m: [0.1, 0.4], on: desk}}
      - {id: bottle, model: bottle, pose: {xy_m: [0.1, -0.4], on: desk}}
      - {id: book, model: book, pose: {xy_m: [-0.2, 0], on: desk}}
  - {id: shelf, model: shelf, pose: {xy_m: [7.8, 5.5], yaw_deg: 180}}
  - {id: b1, model: book, pose: {xy_m: [7.8, 5.3], yaw_deg: 180, on: shelf, level: 1}}
  - {id: b2, model: book, pose: {xy_m: [7.8, 5.4], yaw_deg: 180, on: shelf, level: 1}}
  - {id: b3, model: book, pose: {xy_m: [7.8, 5.5], yaw_deg: 180, on: shelf, level: 2}}
  - {id: b4, model: book, pose: {xy_m: [7.8, 5.6], yaw_deg: 180, on: shelf, level: 2}}
test_changes:
  moved:
    - {id: d.mug_0_0, pose: {xy_m: [1.4, 1.0], on: d.desk_0_0}}
)" + generate;
}

const char* kGenerate =
    "  generate: {seed: 3, moved_fraction: 0.2, removed_fraction: 0.1, "
    "new_fraction: 0.1}\n";

TEST(PlaceGenTest, TopsUpTheListedChangesToTheFractions) {
  auto place = ParsePlace(Floor(kGenerate), "gen.yaml");
  ASSERT_TRUE(place.ok()) << place.status();
  // 34 movable (30 on the desks, 4 books), 35 objects.
  EXPECT_EQ(place->test.moved.size(), 7u);          // round(0.2 * 34)
  EXPECT_EQ(place->test.removed.size(), 3u);        // round(0.1 * 34)
  EXPECT_EQ(place->test.added.size(), 4u);          // round(0.1 * 35)
  EXPECT_EQ(place->test.moved[0].id, "d.mug_0_0");  // the listed one first
  std::set<std::string> touched;
  for (const auto& m : place->test.moved) {
    EXPECT_TRUE(touched.insert(m.id).second) << m.id << " changed twice";
  }
  for (const auto& r : place->test.removed) {
    EXPECT_TRUE(touched.insert(r).second) << r << " changed twice";
  }
  for (const std::string& id : touched) {
    const PlaceObject* o = place->FindObject(id);
    ASSERT_NE(o, nullptr) << id;
    EXPECT_TRUE(CategoryMovable(o->model)) << id;
    EXPECT_NE(o->model, "desk") << id << " carries things and must stay";
  }
}

TEST(PlaceGenTest, MovesLookNatural) {
  auto place = ParsePlace(Floor(kGenerate), "gen.yaml");
  ASSERT_TRUE(place.ok()) << place.status();
  for (size_t i = 1; i < place->test.moved.size(); ++i) {
    const auto& m = place->test.moved[i];
    const PlaceObject* o = place->FindObject(m.id);
    if (o->pose.on.empty()) {
      // Floor things shift 0.15-0.6 m and turn at most 40°.
      const double d = (m.pose.xy_m - o->pose.xy_m).norm();
      EXPECT_GE(d, 0.15 - 1e-9) << m.id;
      EXPECT_LE(d, 0.6 + 1e-9) << m.id;
      EXPECT_LE(std::abs(m.pose.yaw_deg - o->pose.yaw_deg), 40.0) << m.id;
      EXPECT_TRUE(m.pose.on.empty()) << m.id;
    } else {
      // Things on a support go to a support of the same kind.
      const PlaceObject* from = place->FindObject(o->pose.on);
      const PlaceObject* to = place->FindObject(m.pose.on);
      ASSERT_NE(to, nullptr) << m.id;
      EXPECT_EQ(from->model, to->model) << m.id;
    }
  }
}

TEST(PlaceGenTest, NewObjectsLookUnseen) {
  auto place = ParsePlace(Floor(kGenerate), "gen.yaml");
  ASSERT_TRUE(place.ok()) << place.status();
  for (const PlaceObject& n : place->test.added) {
    ASSERT_NE(FindModel(n.model), nullptr);
    ASSERT_EQ(n.textures.size(), FindModel(n.model)->slot_recipes.size());
    for (const PlaceObject& o : place->objects) {
      EXPECT_NE(n.textures[0].seed, o.textures[0].seed) << n.id << " " << o.id;
    }
  }
}

TEST(PlaceGenTest, SameFileSameChangesOtherSeedOthers) {
  auto a = ParsePlace(Floor(kGenerate), "gen.yaml");
  auto b = ParsePlace(Floor(kGenerate), "gen.yaml");
  std::string other = kGenerate;
  other.replace(other.find("seed: 3"), 7, "seed: 4");
  auto c = ParsePlace(Floor(other), "gen.yaml");
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  auto ids = [](const Place& p) {
    std::string s;
    for (const auto& m : p.test.moved) {
      s += m.id + "@" + std::to_string(m.pose.xy_m.x()) + "," +
           std::to_string(m.pose.xy_m.y()) + ";";
    }
    for (const auto& r : p.test.removed) s += "-" + r + ";";
    for (const auto& n : p.test.added) {
      s += "+" + n.id + "@" + std::to_string(n.pose.xy_m.x()) + ";";
    }
    return s;
  };
  EXPECT_EQ(ids(*a), ids(*b));
  EXPECT_NE(ids(*a), ids(*c));
}

TEST(PlaceGenTest, ImpossibleFractionsNameTheLine) {
  // A 0.6 m square room with a bin in the middle: no room for anything new.
  const std::string text = R"(place: tiny
rooms:
  - name: r
    polygon_m: [[0, 0], [0.6, 0], [0.6, 0.6], [0, 0.6]]
objects:
  - {id: bin, model: bin, pose: {xy_m: [0.3, 0.3]}}
test_changes:
  generate: {seed: 1, moved_fraction: 0, removed_fraction: 0, new_fraction: 0.5}
)";
  auto place = ParsePlace(text, "tiny.yaml");
  ASSERT_FALSE(place.ok());
  EXPECT_NE(place.status().message().find("tiny.yaml:8:"), std::string::npos)
      << place.status();
  EXPECT_NE(place.status().message().find("0 of 1 new"), std::string::npos)
      << place.status();
}

TEST(PlaceGenTest, BadFractionAndOpeningOffTheWalls) {
  std::string bad = kGenerate;
  bad.replace(bad.find("moved_fraction: 0.2"), 19, "moved_fraction: 0.9");
  auto place = ParsePlace(Floor(bad), "gen.yaml");
  ASSERT_FALSE(place.ok());
  EXPECT_NE(place.status().message().find("moved_fraction"), std::string::npos)
      << place.status();
  std::string door = Floor("");
  door.replace(door.find("objects:"), 8,
               "openings:\n  - {center_m: [4, 3], width_m: 1}\nobjects:");
  place = ParsePlace(door, "door.yaml");
  ASSERT_FALSE(place.ok());
  EXPECT_NE(place.status().message().find("door.yaml:6:"), std::string::npos)
      << place.status();
  EXPECT_NE(place.status().message().find("does not lie within a wall"),
            std::string::npos)
      << place.status();
}

}  // namespace
}  // namespace rir::sim
