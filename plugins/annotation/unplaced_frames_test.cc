// Frames SfM did not place (no trajectory pose within kMaxTrajectoryGapS):
// every annotation node and the label metric skip them, say how many, and
// run on the rest. The scene of association_test (two boxes, a mug, a wall,
// six views); the trajectory is the ground truth without tick 0, which lies
// before its first pose.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/labels/annotation_types.h"
#include "plugins/annotation/test_scene.h"

namespace rir::annotation {
namespace {

using testing::Box;
using testing::BoxesTruth;
using testing::LookAt;
using testing::RenderFrame;
using testing::TestRig;

namespace fs = std::filesystem;

bool Mentions(const std::vector<std::string>& statuses,
              const std::string& text) {
  for (const std::string& s : statuses) {
    if (s.find(text) != std::string::npos) return true;
  }
  return false;
}

class UnplacedFramesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const char* plugin : {"annotation", "evaluation"}) {
      StatusOr<const PluginInfo*> info =
          PluginLoader::Global().Load(plugin, NodeRegistry::Global());
      ASSERT_TRUE(info.ok()) << info.status();
    }
  }
  void SetUp() override {
    rig_ = TestRig();
    const std::vector<Box> boxes = {
        Box{{2.0, -0.4, 0.5}, {2.4, 0.0, 1.0}, 1, {60, 120, 200}},
        Box{{2.0, 0.0, 0.5}, {2.4, 0.4, 1.0}, 2, {60, 120, 200}},
        Box{{1.9, 0.6, 0.5}, {2.0, 0.7, 0.65}, 3, {30, 30, 30}},
        Box{{3.0, -4.0, 0.0}, {3.1, 4.0, 2.5}, 10, {200, 200, 200}}};
    for (int i = 0; i < 6; ++i) {
      const double y = -0.3 + 0.12 * i;
      const Rigid3d pose = LookAt({0.2 * (i % 2), y, 1.1}, {2.0, 0.1, 0.8});
      frames_.push_back(RenderFrame(boxes, rig_, pose, i));
    }
    for (const RigFrame& f : frames_) {
      if (f.tick != 0) {
        without_first_.entries.push_back({f.timestamp_s, *f.world_from_base});
      }
    }
  }
  void Feed(NodeRunner& runner, bool trajectory = true) const {
    ASSERT_TRUE(runner.status().ok()) << runner.status();
    runner.SetSide("SEQUENCE", InMemorySequencePacket(rig_, frames_).value());
    runner.SetSide("RIG", Packet::Make(rig_));
    if (trajectory) runner.SetSide("TRAJECTORY", Packet::Make(without_first_));
  }
  // Ground-truth polygons of ticks 0, 2 and 5 (poses are not needed).
  AnnotationSet Annotate() const {
    NodeRunner runner(
        "type: annotation/SimulatedAnnotator\nparams: {ticks: [0, 2, 5]}");
    Feed(runner, /*trajectory=*/false);
    runner.SetSide("TRUTH", Packet::Make(BoxesTruth()));
    Status run = runner.Run();
    EXPECT_TRUE(run.ok()) << run;
    return *runner.Outputs("ANNOTATIONS").at(0).Get<AnnotationSet>().value();
  }

  Rig rig_;
  std::vector<RigFrame> frames_;
  Trajectory without_first_;
};

TEST_F(UnplacedFramesTest, SelectViewsSkipsTheUnplacedFrame) {
  // 5 cm voxels: at 160x120 a 1 cm voxel of the wall holds < 1 point.
  NodeRunner runner(
      "type: annotation/SelectViews\nparams: {voxel_size_m: 0.05}");
  Feed(runner);
  const Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(runner.counters().at("unplaced_frames"), 1);
  EXPECT_TRUE(Mentions(runner.statuses(), "skipped 1 of 6 frames"));
  EXPECT_TRUE(Mentions(runner.statuses(), "ticks 0"));
  const ImageSelection& sel =
      *runner.Outputs("SELECTION").at(0).Get<ImageSelection>().value();
  ASSERT_FALSE(sel.images.empty());
  for (const ImageKey& key : sel.images) EXPECT_NE(key.tick, 0);
}

TEST_F(UnplacedFramesTest, AnnotatorSkipsAnnotatedImageOfTheUnplacedFrame) {
  NodeRunner runner(
      "type: annotation/SimulatedAnnotator\nparams: {ticks: [0, 2, 5]}");
  Feed(runner);
  runner.SetSide("TRUTH", Packet::Make(BoxesTruth()));
  const Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(runner.counters().at("skipped_unplaced_images"), 1);
  EXPECT_TRUE(Mentions(runner.statuses(), "cam0/000000"));
  const AnnotationSet& set =
      *runner.Outputs("ANNOTATIONS").at(0).Get<AnnotationSet>().value();
  EXPECT_EQ(set.images.size(), 2u);
  EXPECT_FALSE(set.images.count(ImageKey{0, 0}));
}

// Association and propagation run on the placed frames; the metric scores
// the unplaced frame's pixels as missed (default) or leaves them out, and
// says so either way.
TEST_F(UnplacedFramesTest, ChainRunsOnThePlacedFramesAndTheMetricSaysSo) {
  const AnnotationSet annotations = Annotate();
  ASSERT_EQ(annotations.images.size(), 3u);
  NodeRunner assoc("type: annotation/AssociateInstances");
  Feed(assoc);
  assoc.SetSide("ANNOTATIONS", Packet::Make(annotations));
  Status run = assoc.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(assoc.counters().at("unplaced_frames"), 1);
  EXPECT_EQ(assoc.counters().at("skipped_unplaced_images"), 1);
  EXPECT_TRUE(Mentions(assoc.statuses(), "ANNOTATIONS: skipped 1 image"));
  const InstanceAssociation& a =
      *assoc.Outputs("ASSOCIATION").at(0).Get<InstanceAssociation>().value();
  EXPECT_EQ(a.local_to_global.size(), 2u);
  EXPECT_FALSE(a.local_to_global.count(ImageKey{0, 0}));

  NodeRunner prop("type: annotation/PropagateLabels");
  Feed(prop);
  prop.SetSide("LABELS", assoc.Outputs("LABELS").at(0));
  run = prop.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(prop.counters().at("unplaced_frames"), 1);
  const LabelMapSet& maps =
      *prop.Outputs("PROPAGATED").at(0).Get<LabelMapSet>().value();
  ASSERT_EQ(maps.ids.size(), 5u);  // ticks 1..5
  EXPECT_FALSE(maps.ids.count(ImageKey{0, 0}));

  const fs::path report = fs::temp_directory_path() /
                          ("rir_unplaced_" + std::to_string(::getpid()));
  auto metric = [&](const std::string& unplaced) -> nlohmann::json {
    NodeRunner m("type: evaluation/LabelMetrics\nparams: {unplaced: " +
                 unplaced + ", report_path: \"" + report.string() + "\"}");
    Feed(m);
    m.SetSide("TRUTH", Packet::Make(BoxesTruth()));
    m.SetSide("PREDICTED", prop.Outputs("PROPAGATED").at(0));
    const Status s = m.Run();
    EXPECT_TRUE(s.ok()) << s;
    EXPECT_EQ(m.counters().at("unplaced_images"), 1);
    std::ifstream in(report);
    nlohmann::json j = nlohmann::json::parse(in);
    fs::remove(report);
    return j;
  };
  const nlohmann::json scored = metric("unlabelled");
  const nlohmann::json excluded = metric("excluded");
  // The ground-truth pixels of tick 0: what recall misses.
  int64_t truth_px = 0;
  const RigFrame& first = frames_[0];
  for (int r = 0; r < first.images[0].depth.rows; ++r) {
    for (int c = 0; c < first.images[0].depth.cols; ++c) {
      truth_px += first.labels[0]->ids.at<int32_t>(r, c) != 0 &&
                  first.images[0].depth.at<float>(r, c) > 0.0f;
    }
  }
  ASSERT_GT(truth_px, 1000);
  for (const nlohmann::json* j : {&scored, &excluded}) {
    EXPECT_EQ((*j)["unplaced"]["frames"], 1);
    EXPECT_EQ((*j)["unplaced"]["ticks"], nlohmann::json::array({0}));
    EXPECT_EQ((*j)["unplaced"]["images"], 1);
    EXPECT_EQ((*j)["unplaced"]["truth_px"], truth_px);
  }
  const nlohmann::json& si = scored["place"]["instance"];
  const nlohmann::json& ei = excluded["place"]["instance"];
  EXPECT_EQ(si["evaluated_px"].get<int64_t>(),
            ei["evaluated_px"].get<int64_t>() + truth_px);
  EXPECT_EQ(si["correct_px"], ei["correct_px"]);
  EXPECT_EQ(si["predicted_px"], ei["predicted_px"]);
  EXPECT_LT(si["recall"].get<double>(), ei["recall"].get<double>());
  EXPECT_EQ(scored["images"].size(), 6u);
  EXPECT_EQ(excluded["images"].size(), 5u);
  EXPECT_NE(scored["summary"].get<std::string>().find(
                "1 images of 1 unplaced frames"),
            std::string::npos)
      << scored["summary"];
}

// Nothing placed is an error that says so, not an empty result.
TEST_F(UnplacedFramesTest, NoPlacedFrameIsAnError) {
  Trajectory far;
  far.entries.push_back({100.0, Rigid3d()});
  far.entries.push_back({101.0, Rigid3d()});
  without_first_ = far;
  NodeRunner runner("type: annotation/SelectViews");
  Feed(runner);
  const Status run = runner.Run();
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("none of the 6 frames has a pose"),
            std::string::npos)
      << run;
}

}  // namespace
}  // namespace rir::annotation
