// place/SelectKeyframes and place/DenseCloud through the plugin: the box
// room with tick 0 unplaced (no trajectory pose) and label maps on disk for
// some images only (the others count as images without labels).

#include <gtest/gtest.h>

#include <filesystem>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/ply_writer.h"
#include "engine/vision/place/keyframes.h"
#include "plugins/place/box_room.h"

namespace rir::place {
namespace {

namespace fs = std::filesystem;

class PlaceNodesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("place", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    rig_ = testing::TestRig();
    const std::vector<Eigen::Vector3d> targets = {
        {3, 0, 1.5}, {3, 0, 1.5}, {0, 3, 1.5}, {-3, 0, 1.5}, {0, -3, 1.5}};
    for (size_t i = 0; i < targets.size(); ++i) {
      frames_.push_back(testing::RenderFrame(testing::BoxRoom(), rig_,
                                             testing::Looking(targets[i]),
                                             static_cast<int64_t>(i)));
    }
    dir_ = fs::temp_directory_path() /
           ("rir_place_nodes_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    // Tick 0 is unplaced.
    trajectory_ = annotation::testing::TrajectoryWithout(frames_, {0});
    // Label maps of ticks 1..3 only (tick 4 has none).
    labels_ = annotation::testing::WriteLabelFiles(
        rig_, frames_, {1, 2, 3}, testing::RoomInstances(), dir_ / "place");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Feed(NodeRunner& runner) const {
    annotation::testing::FeedBuilder(runner, rig_, frames_, trajectory_,
                                     labels_);
  }

  Rig rig_;
  std::vector<RigFrame> frames_;
  Trajectory trajectory_;
  ArtifactList labels_;
  fs::path dir_;
};

TEST_F(PlaceNodesTest, SelectKeyframesSkipsUnplacedAndStoresLabels) {
  const std::string out = (dir_ / "place/keyframes").string();
  NodeRunner runner("type: place/SelectKeyframes\nparams: {dir: \"" + out +
                    "\", voxel_size_m: 0.1, min_points: 2, pixel_stride: 1, "
                    "coverage_target: 1.0}");
  Feed(runner);
  const Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(runner.counters().at("unplaced_frames"), 1);
  EXPECT_EQ(runner.counters().at("keyframes"), 4);
  EXPECT_EQ(runner.counters().at("images_without_labels"), 1);  // tick 4
  const ArtifactList& files =
      *runner.Outputs("ARTIFACTS").at(0).Get<ArtifactList>().value();
  ASSERT_EQ(files.items.size(), 1u);
  EXPECT_EQ(files.items[0].kind, "keyframes");
  EXPECT_EQ(files.items[0].count, 4);
  StatusOr<KeyframeSet> set = LoadKeyframes(out);
  ASSERT_TRUE(set.ok()) << set.status();
  std::vector<int64_t> ticks;
  for (const Keyframe& k : set->frames) ticks.push_back(k.training_tick);
  EXPECT_EQ(ticks, (std::vector<int64_t>{1, 2, 3, 4}));
  EXPECT_EQ(set->summary.labelled_images, 3);
  StatusOr<std::shared_ptr<const KeyframeImages>> last = set->Images(3);
  StatusOr<std::shared_ptr<const KeyframeImages>> first = set->Images(0);
  ASSERT_TRUE(last.ok() && first.ok());
  EXPECT_TRUE((*last)->labels[0].empty());
  EXPECT_EQ(cv::countNonZero((*first)->labels[0] != frames_[1].labels[0]->ids),
            0);
  EXPECT_EQ(set->instances.instances.size(), 6u);
  // A rig sequence that is not a keyframe folder is not replaced.
  NodeRunner again("type: place/SelectKeyframes\nparams: {dir: \"" +
                   (dir_ / "place/keyframes").string() + "\"}");
  fs::remove(dir_ / "place/keyframes/keyframes.yaml");
  Feed(again);
  const Status refused = again.Run();
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("not a keyframe folder"), std::string::npos)
      << refused;
}

TEST_F(PlaceNodesTest, DenseCloudWritesTheLabelledCloud) {
  const std::string ply = (dir_ / "place/cloud.ply").string();
  NodeRunner runner("type: place/DenseCloud\nparams: {path: \"" + ply +
                    "\", voxel_size_m: 0.05}");
  Feed(runner);
  const Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(runner.counters().at("images"), 4);
  EXPECT_EQ(runner.counters().at("images_without_labels"), 1);
  StatusOr<LabelledCloud> cloud = ReadLabelledPly(ply);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  const ArtifactList& files =
      *runner.Outputs("ARTIFACTS").at(0).Get<ArtifactList>().value();
  ASSERT_EQ(files.items.size(), 1u);
  EXPECT_EQ(files.items[0].kind, "cloud");
  EXPECT_EQ(files.items[0].count, static_cast<int64_t>(cloud->points.size()));
  // Tick 4 looks at the -y wall (id 6) and has no label map: its points
  // are unlabelled; the walls of ticks 1..3 carry their ids.
  int wall6 = 0, unlabelled_far_y = 0, wall3 = 0;
  for (size_t i = 0; i < cloud->points.size(); ++i) {
    wall6 += cloud->instances[i] == 6;
    wall3 += cloud->instances[i] == 3;
    unlabelled_far_y +=
        cloud->instances[i] == 0 && cloud->points[i].y() < -2.99f;
  }
  EXPECT_EQ(wall6, 0);
  EXPECT_GT(wall3, 100);
  EXPECT_GT(unlabelled_far_y, 100);
  EXPECT_EQ(cloud->category_names,
            (std::vector<std::string>{"ceiling", "floor", "wall"}));
}

}  // namespace
}  // namespace rir::place
