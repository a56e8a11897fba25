// annotation/PlaceManifest: place.yaml from the writers' records, in input
// order with paths relative to the place; records outside the place or two
// of one kind are refused and nothing is written.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "engine/runtime/node_runner.h"
#include "engine/vision/io/artifacts.h"
#include "plugins/annotation/test_scene.h"

namespace rir::annotation {
namespace {

namespace fs = std::filesystem;

class PlaceManifestTest : public testing::AnnotationNodeTest {
 protected:
  PlaceManifestTest() : AnnotationNodeTest("rir_place_manifest") {}
  void SetUp() override {
    AnnotationNodeTest::SetUp();
    fs::create_directories(dir_ / "labels");
  }

  Status Run(const ArtifactList& files, const ArtifactList& labels) {
    NodeRunner runner("type: annotation/PlaceManifest\nparams: {path: " +
                      dir_.string() + ", made_by: test}");
    RIR_RETURN_IF_ERROR(runner.status());
    runner.SetSide("FILES", Packet::Make(files));
    runner.SetSide("LABELS", Packet::Make(labels));
    return runner.Run();
  }
};

TEST_F(PlaceManifestTest, ListsRecordsInInputOrderRelativeToThePlace) {
  ArtifactList files, labels;
  files.items.push_back({"rig", (dir_ / "calibrated_rig.yaml").string(), false,
                         "the rig", "RIG input", 4});
  labels.items.push_back({"labels", (dir_ / "labels").string(), true,
                          "label maps", "annotation/PropagateLabels", 12});
  labels.items.push_back({"instances", (dir_ / "instances.yaml").string(),
                          false, "instances", "annotation/PropagateLabels",
                          -1});
  const Status run = Run(files, labels);
  ASSERT_TRUE(run.ok()) << run;
  const YAML::Node place = YAML::LoadFile((dir_ / "place.yaml").string());
  EXPECT_EQ(place["made_by"].as<std::string>(), "test");
  EXPECT_FALSE(place["sequence"]);  // SEQUENCE unconnected
  const YAML::Node entries = place["entries"];
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0]["name"].as<std::string>(), "rig");
  EXPECT_EQ(entries[0]["path"].as<std::string>(), "calibrated_rig.yaml");
  EXPECT_EQ(entries[0]["count"].as<int>(), 4);
  EXPECT_EQ(entries[1]["path"].as<std::string>(), "labels");
  EXPECT_EQ(entries[1]["kind"].as<std::string>(), "dir");
  EXPECT_EQ(entries[2]["name"].as<std::string>(), "instances");
  EXPECT_FALSE(entries[2]["count"]);
}

TEST_F(PlaceManifestTest, RecordOutsideThePlaceOrTwiceOneKindIsRefused) {
  ArtifactList files, labels;
  labels.items.push_back({"labels", (dir_ / "labels").string(), true, "maps",
                          "annotation/PropagateLabels", 1});
  files.items.push_back({"sfm", (dir_.parent_path() / "elsewhere").string(),
                         true, "sfm", "sfm/WriteSfm", -1});
  Status run = Run(files, labels);
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("FILES: record 'sfm' of sfm/WriteSfm"),
            std::string::npos)
      << run;
  EXPECT_NE(run.ToString().find("is not inside the place directory"),
            std::string::npos)
      << run;
  EXPECT_FALSE(fs::exists(dir_ / "place.yaml"));
  files.items = {
      {"labels", (dir_ / "labels").string(), true, "maps", "LABELS input", 1}};
  run = Run(files, labels);
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("LABELS: a second record of kind 'labels' "
                                "(the first came on FILES)"),
            std::string::npos)
      << run;
  EXPECT_FALSE(fs::exists(dir_ / "place.yaml"));
}

}  // namespace
}  // namespace rir::annotation
