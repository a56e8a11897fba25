// The sfm nodes through NodeRunner, with the plugin loaded as a graph would.
#include "plugins/sfm/nodes.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "engine/runtime/graph.h"
#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/runtime/scheduler.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/metrics/trajectory_metrics.h"
#include "plugins/sfm/pipeline/keypoints.h"

namespace rir::sfm {
namespace {

class SfmNodesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = PluginLoader::Global().Load("sfm", NodeRegistry::Global());
    ASSERT_TRUE(loaded.ok()) << loaded.status();
  }
};

TEST_F(SfmNodesTest, DefaultParamsAreValid) {
  for (const char* type : {"sfm/Keypoints", "sfm/PanoramicSfm"}) {
    NodeRunner runner(std::string("type: ") + type);
    EXPECT_TRUE(runner.status().ok()) << type << ": " << runner.status();
  }
  NodeRunner writer("type: sfm/WriteSfm\nparams: {dir: /tmp/x}");
  EXPECT_TRUE(writer.status().ok()) << writer.status();
}

TEST_F(SfmNodesTest, BadParamIsNamed) {
  NodeRunner runner("type: sfm/PanoramicSfm\nparams: {segment_frames: 1}");
  ASSERT_FALSE(runner.status().ok());
  EXPECT_NE(runner.status().ToString().find("segment_frames"),
            std::string::npos);
}

TEST_F(SfmNodesTest, KeypointsSfmAndWriterOnRealFrames) {
  const char* data = std::getenv("RIR_DATA_DIR");
  const std::string path =
      std::string(data ? data : "") + "/7scenes-redkitchen-a";
  if (!data || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "real data not found at " << path;
  }
  DatasetOptions selection;
  selection.last = 11;
  auto reader = OpenDataset(path, selection);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const Rig rig = (*reader)->rig();

  NodeRunner keypoints("type: sfm/Keypoints");
  ASSERT_TRUE(keypoints.status().ok()) << keypoints.status();
  keypoints.SetSide("RIG", Packet::Make(rig));
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    auto frame = (*reader)->ReadFrame(i);
    ASSERT_TRUE(frame.ok()) << frame.status();
    const double t = frame->timestamp_s;
    keypoints.AddInput("FRAMES", Packet::Make(std::move(*frame), i, t));
  }
  ASSERT_TRUE(keypoints.Run().ok());
  ASSERT_EQ(keypoints.Outputs("KEYPOINTS").size(), 12u);
  EXPECT_GT(keypoints.counters().at("keypoints"), 12 * 200.0);

  NodeRunner sfm("type: sfm/PanoramicSfm\nparams: {planar: false}");
  ASSERT_TRUE(sfm.status().ok()) << sfm.status();
  sfm.SetSide("RIG", Packet::Make(rig));
  for (const Packet& p : keypoints.Outputs("KEYPOINTS")) {
    sfm.AddInput("KEYPOINTS", p);
  }
  const Status run = sfm.Run();
  ASSERT_TRUE(run.ok()) << run;
  auto trajectory = sfm.Outputs("TRAJECTORY").at(0).Get<Trajectory>();
  ASSERT_TRUE(trajectory.ok());
  EXPECT_EQ((*trajectory)->entries.size(), 12u);
  // Its stages, in order, through NodeContext::SetStatus.
  const std::vector<std::string>& stages = sfm.statuses();
  ASSERT_GE(stages.size(), 6u);
  EXPECT_EQ(stages.front(), "vocabulary and bag of words of 12 frames");
  EXPECT_EQ(stages[1], "sequential pairs of 12 frames");
  EXPECT_EQ(stages[2], "loop search over 12 images");
  EXPECT_EQ(stages[3].rfind("verifying ", 0), 0u) << stages[3];
  EXPECT_EQ(stages[4], "pose graph and loop gate");
  EXPECT_EQ(stages[5], "bundle adjustment round 0: all 12 frames");
  EXPECT_EQ(stages.back(), "flagging frames");

  const std::string dir = ::testing::TempDir() + "/sfm_nodes_test";
  NodeRunner writer("type: sfm/WriteSfm\nparams: {dir: " + dir + "}");
  ASSERT_TRUE(writer.status().ok()) << writer.status();
  writer.SetSide("TRAJECTORY", sfm.Outputs("TRAJECTORY").at(0));
  writer.SetSide("RIG", sfm.Outputs("CALIBRATED_RIG").at(0));
  writer.SetSide("REPORT", sfm.Outputs("REPORT").at(0));
  writer.SetSide("CLOUD", sfm.Outputs("CLOUD").at(0));
  ASSERT_TRUE(writer.Run().ok());
  auto back = ReadTumTrajectory(dir + "/trajectory.txt");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->entries.size(), 12u);
  for (const char* f : {"rig.yaml", "cloud.ply", "report.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
}

// graphs/sfm_handheld.yaml as `rir run` runs it, on the real 7-Scenes
// sample: the files it promises, and an ATE under a loose bound (so that a
// regression fails CI; the benchmark holds the 0.4 cm goal).
TEST_F(SfmNodesTest, HandheldGraphOnSevenScenesUnderLooseAteBound) {
  const char* data = std::getenv("RIR_DATA_DIR");
  const char* source = std::getenv("RIR_SOURCE_DIR");
  const std::string path =
      std::string(data ? data : "") + "/7scenes-redkitchen-a";
  if (!data || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "real data not found at " << path;
  }
  ASSERT_NE(source, nullptr) << "RIR_SOURCE_DIR not set (rir_test sets it)";
  auto sources = PluginLoader::Global().Load("sources", NodeRegistry::Global());
  ASSERT_TRUE(sources.ok()) << sources.status();
  const std::string dir = ::testing::TempDir() + "/sfm_handheld_graph";
  Diagnostics diags;
  GraphConfig config =
      ParseGraphFile(std::string(source) + "/graphs/sfm_handheld.yaml", &diags);
  ApplyOverrides({"input=" + path, "output=" + dir}, &config, &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  ValidatedGraph graph = ValidateGraph(config, NodeRegistry::Global(), &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  RunOptions options;
  options.threads = 2;
  RunReport report;
  const Status run = RunGraph(graph, options, &report);
  ASSERT_TRUE(run.ok()) << run;

  auto estimate = ReadTumTrajectory(dir + "/trajectory.txt");
  ASSERT_TRUE(estimate.ok()) << estimate.status();
  EXPECT_EQ(estimate->entries.size(), 50u);
  for (const char* f : {"rig.yaml", "cloud.ply", "report.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  auto reader = OpenDataset(path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  Trajectory truth;
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    auto frame = (*reader)->ReadFrame(i);
    ASSERT_TRUE(frame.ok()) << frame.status();
    truth.entries.push_back({frame->timestamp_s, *frame->world_from_base});
  }
  auto ate = ComputeAte(truth, *estimate);
  ASSERT_TRUE(ate.ok()) << ate.status();
  // Measured 0.359 cm, plus ~20 % (as sfm_panoramic_sfm_test).
  EXPECT_LT(ate->rmse_m, 0.0043);
}

}  // namespace
}  // namespace rir::sfm
