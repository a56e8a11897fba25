// The sources plugin's nodes through NodeRunner, on the real samples.
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/io_test_util.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {
namespace fs = std::filesystem;
using testing::Contains;
using testing::TempDir;

class SourcesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("sources", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    seven_ = testing::DataDir() + "/7scenes-redkitchen-a";
    if (testing::DataDir().empty() || !fs::exists(seven_)) {
      GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << seven_;
    }
  }
  std::string seven_;
};

TEST_F(SourcesTest, RegistersVisionTypesAndAllNodes) {
  EXPECT_TRUE(TypeRegistry::Global().Has("rir.RigFrame"));
  for (const char* type :
       {"sources/RigSequence", "sources/TumRgbd", "sources/FrameFolder",
        "sources/Apc", "sources/Icl", "sources/WriteRigSequence",
        "sources/WriteTrajectory", "sources/WritePointCloud"}) {
    EXPECT_NE(NodeRegistry::Global().Find(type), nullptr) << type;
  }
}

TEST_F(SourcesTest, FrameFolderEmitsFramesRigAndGroundTruth) {
  NodeRunner runner("type: sources/FrameFolder\nparams: {path: " + seven_ +
                    ", first: 10, stride: 10}\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  const std::vector<Packet>& frames = runner.Outputs("FRAMES");
  ASSERT_EQ(frames.size(), 4u);  // dataset frames 10, 20, 30, 40
  const RigFrame* f = frames[1].Get<RigFrame>().value();
  EXPECT_EQ(frames[1].tick(), 1);
  EXPECT_NEAR(frames[1].timestamp_s(), (8 + 20) / 30.0, 1e-9);
  EXPECT_EQ(f->images[0].depth.type(), CV_32FC1);
  ASSERT_EQ(runner.Outputs("RIG").size(), 1u);
  // Raw Kinect v1 (7-Scenes): the colour camera, depth registered to it.
  EXPECT_EQ(runner.Outputs("RIG")[0].Get<Rig>().value()->cameras[0].fx, 525);
  ASSERT_EQ(runner.Outputs("GROUNDTRUTH").size(), 1u);
  const Trajectory* gt =
      runner.Outputs("GROUNDTRUTH")[0].Get<Trajectory>().value();
  ASSERT_EQ(gt->entries.size(), 4u);
  EXPECT_LT((gt->entries[1].pose.translation - f->world_from_base->translation)
                .norm(),
            1e-12);
}

TEST_F(SourcesTest, ApcEmitsInstances) {
  const std::string apc =
      testing::DataDir() + "/apc2016-shelf-scene0000/scene-0000";
  NodeRunner runner("type: sources/Apc\nparams: {path: " + apc +
                    ", last: 1}\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(runner.Outputs("FRAMES").size(), 2u);
  ASSERT_EQ(runner.Outputs("INSTANCES").size(), 1u);
  EXPECT_EQ(runner.Outputs("INSTANCES")[0]
                .Get<InstanceTable>()
                .value()
                ->instances.size(),
            4u);
}

TEST_F(SourcesTest, BadPathAndMissingParamAreClearErrors) {
  NodeRunner missing("type: sources/FrameFolder\n");
  EXPECT_FALSE(missing.status().ok());
  EXPECT_TRUE(Contains(missing.status().ToString(), "path"))
      << missing.status();
  NodeRunner bad("type: sources/TumRgbd\nparams: {path: /nonexistent/tum}\n");
  ASSERT_TRUE(bad.status().ok()) << bad.status();
  const Status run = bad.Run();
  ASSERT_FALSE(run.ok());
  EXPECT_TRUE(Contains(run.ToString(), "/nonexistent/tum")) << run;
}

TEST_F(SourcesTest, WritersProduceReadableSequenceTrajectoryAndCloud) {
  NodeRunner source("type: sources/FrameFolder\nparams: {path: " + seven_ +
                    ", last: 5}\n");
  ASSERT_TRUE(source.Run().ok());
  TempDir dir;
  NodeRunner seq("type: sources/WriteRigSequence\nparams: {path: " +
                 (dir / "seq") + "}\n");
  ASSERT_TRUE(seq.status().ok()) << seq.status();
  seq.SetSide("RIG", source.Outputs("RIG")[0]);
  for (const Packet& p : source.Outputs("FRAMES")) seq.AddInput("FRAMES", p);
  Status run = seq.Run();
  ASSERT_TRUE(run.ok()) << run;
  auto copy = OpenDataset(dir / "seq", {});
  ASSERT_TRUE(copy.ok()) << copy.status();
  EXPECT_EQ((*copy)->num_frames(), 6);
  EXPECT_TRUE((*copy)->ground_truth().poses);

  NodeRunner traj("type: sources/WriteTrajectory\nparams: {path: " +
                  (dir / "traj.txt") + "}\n");
  traj.SetSide("TRAJECTORY", source.Outputs("GROUNDTRUTH")[0]);
  ASSERT_TRUE(traj.Run().ok());
  EXPECT_EQ(ReadTumTrajectory(dir / "traj.txt").value().entries.size(), 6u);

  NodeRunner cloud("type: sources/WritePointCloud\nparams: {path: " +
                   (dir / "cloud.ply") + ", voxel_m: 0.05, pixel_stride: 4}\n");
  ASSERT_TRUE(cloud.status().ok()) << cloud.status();
  cloud.SetSide("RIG", source.Outputs("RIG")[0]);
  for (const Packet& p : source.Outputs("FRAMES")) cloud.AddInput("FRAMES", p);
  run = cloud.Run();
  ASSERT_TRUE(run.ok()) << run;
  const std::string ply = ReadTextFile(dir / "cloud.ply").value();
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  const double points = cloud.counters().at("points_written");
  // Six overlapping views of a kitchen, 5 cm voxels: thousands of points,
  // far fewer than the 6 * 160 * 120 samples.
  EXPECT_GT(points, 1000);
  EXPECT_LT(points, 6 * 160 * 120 / 2);
  NodeRunner by_label("type: sources/WritePointCloud\nparams: {path: " +
                      (dir / "l.ply") + ", color_by: instance}\n");
  by_label.SetSide("RIG", source.Outputs("RIG")[0]);
  by_label.AddInput("FRAMES", source.Outputs("FRAMES")[0]);
  run = by_label.Run();
  EXPECT_FALSE(run.ok());
  EXPECT_TRUE(Contains(run.ToString(), "no label map")) << run;
}

// TRUE_RIG is the rig that took the images: a rig sequence's
// rig_groundtruth.yaml when it has one (the simulator's perturbed rig),
// else the dataset's own rig.
TEST_F(SourcesTest, TrueRigIsTheGroundTruthRigWhenThereIsOne) {
  NodeRunner source("type: sources/FrameFolder\nparams: {path: " + seven_ +
                    ", last: 1}\n");
  ASSERT_TRUE(source.Run().ok());
  const Rig nominal = *source.Outputs("RIG")[0].Get<Rig>().value();
  ASSERT_EQ(source.Outputs("TRUE_RIG").size(), 1u);
  EXPECT_EQ((source.Outputs("TRUE_RIG")[0]
                 .Get<Rig>()
                 .value()
                 ->cameras[0]
                 .base_from_camera.translation -
             nominal.cameras[0].base_from_camera.translation)
                .norm(),
            0.0);
  Rig perturbed = nominal;
  perturbed.cameras[0].base_from_camera.translation.x() += 0.004;
  TempDir dir;
  NodeRunner seq("type: sources/WriteRigSequence\nparams: {path: " +
                 (dir / "seq") + "}\n");
  seq.SetSide("RIG", source.Outputs("RIG")[0]);
  seq.SetSide("TRUE_RIG", Packet::Make(perturbed));
  for (const Packet& p : source.Outputs("FRAMES")) seq.AddInput("FRAMES", p);
  ASSERT_TRUE(seq.Run().ok());
  NodeRunner back("type: sources/RigSequence\nparams: {path: " + (dir / "seq") +
                  "}\n");
  ASSERT_TRUE(back.Run().ok());
  const Rig* rig = back.Outputs("RIG")[0].Get<Rig>().value();
  const Rig* true_rig = back.Outputs("TRUE_RIG")[0].Get<Rig>().value();
  EXPECT_NEAR(rig->cameras[0].base_from_camera.translation.x(),
              nominal.cameras[0].base_from_camera.translation.x(), 1e-9);
  EXPECT_NEAR(true_rig->cameras[0].base_from_camera.translation.x(),
              perturbed.cameras[0].base_from_camera.translation.x(), 1e-9);
}

// A run that fails part way (here a frame of the wrong size) leaves no
// sequence at `path`, neither a prefix that reads as a whole one nor the
// partial folder beside it.
TEST_F(SourcesTest, FailedWriteRigSequenceRunLeavesNoSequence) {
  NodeRunner source("type: sources/FrameFolder\nparams: {path: " + seven_ +
                    ", last: 3}\n");
  ASSERT_TRUE(source.Run().ok());
  std::vector<Packet> frames = source.Outputs("FRAMES");
  ASSERT_EQ(frames.size(), 4u);
  RigFrame bad = *frames[3].Get<RigFrame>().value();
  bad.images[0].color = bad.images[0].color(cv::Rect(0, 0, 320, 240)).clone();
  bad.images[0].depth = bad.images[0].depth(cv::Rect(0, 0, 320, 240)).clone();
  frames[3] =
      Packet::Make<RigFrame>(bad, frames[3].tick(), frames[3].timestamp_s());
  TempDir dir;
  NodeRunner seq("type: sources/WriteRigSequence\nparams: {path: " +
                 (dir / "seq") + "}\n");
  ASSERT_TRUE(seq.status().ok()) << seq.status();
  seq.SetSide("RIG", source.Outputs("RIG")[0]);
  for (const Packet& p : frames) seq.AddInput("FRAMES", p);
  const Status run = seq.Run();
  ASSERT_FALSE(run.ok());
  EXPECT_TRUE(Contains(run.ToString(), "320x240")) << run;
  EXPECT_TRUE(fs::is_empty(dir.path())) << "left in " << dir.path();
  EXPECT_FALSE(OpenDataset(dir / "seq", {}).ok());
}

}  // namespace
}  // namespace rir
