// annotation/SelectViews on a synthetic scene with a known optimal answer:
// two boxes far apart, each seen whole by one far camera and in part by a
// near camera. The optimum is the two far cameras; greedy must find exactly
// them, cover everything, and stop.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "engine/runtime/node_runner.h"
#include "engine/vision/camera_model.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "plugins/annotation/test_scene.h"

namespace rir::annotation {
namespace {

using testing::Box;
using testing::RenderFrame;
using testing::TestRig;

using SelectViewsTest = testing::AnnotationNodeTest;

std::vector<Box> TwoBoxes() {
  // Front faces at x = 2.025 m (a voxel centre for 5 cm voxels, so faces do
  // not straddle two voxel layers).
  return {Box{{2.025, -3.4, 0.6}, {2.6, -2.6, 1.4}, 1, {40, 40, 200}},
          Box{{2.025, 2.6, 0.6}, {2.6, 3.4, 1.4}, 2, {200, 40, 40}}};
}

// Feeds one rendered frame per pose (tick i) as the sequence, and the rig
// side input: the set-up every selection test shares.
void FeedFrames(NodeRunner& runner, const std::vector<Box>& boxes,
                const Rig& rig, const std::vector<Rigid3d>& poses) {
  std::vector<RigFrame> frames;
  for (size_t i = 0; i < poses.size(); ++i) {
    frames.push_back(RenderFrame(boxes, rig, poses[i], i));
  }
  runner.SetSide("SEQUENCE", InMemorySequencePacket(rig, frames).value());
  runner.SetSide("RIG", Packet::Make(rig));
}

TEST_F(SelectViewsTest, PicksTheTwoFarViewsAndStops) {
  const Rig rig = TestRig();
  const std::vector<Box> boxes = TwoBoxes();
  NodeRunner runner(R"(
    type: annotation/SelectViews
    params: {voxel_size_m: 0.05, top_view_path: ")" +
                    (std::filesystem::temp_directory_path() /
                     ("rir_select_" + std::to_string(::getpid()) + ".png"))
                        .string() +
                    "\"}");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  // tick 0: near view of box 1; 1: far view of box 1; 2: near view of
  // box 2; 3: far view of box 2; 4: a view of nothing.
  const std::vector<Rigid3d> poses = {
      testing::LookAt({1.5, -3.0, 1.0}, {2.1, -3.0, 1.0}),
      testing::LookAt({0.0, -3.0, 1.0}, {2.1, -3.0, 1.0}),
      testing::LookAt({1.5, 3.0, 1.0}, {2.1, 3.0, 1.0}),
      testing::LookAt({0.0, 3.0, 1.0}, {2.1, 3.0, 1.0}),
      testing::LookAt({0.0, 0.0, 1.0}, {-2.0, 0.0, 1.0})};
  FeedFrames(runner, boxes, rig, poses);
  Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  const ImageSelection& sel =
      *runner.Outputs("SELECTION").at(0).Get<ImageSelection>().value();
  ASSERT_EQ(sel.images.size(), 2u);
  // Equal gains (symmetric scene): the smaller tick first.
  EXPECT_EQ(sel.images[0].tick, 1);
  EXPECT_EQ(sel.images[1].tick, 3);
  EXPECT_GT(sel.total_surface_voxels, 100);
  EXPECT_EQ(sel.covered_after.back(), sel.total_surface_voxels);
  EXPECT_LT(sel.covered_after[0], sel.covered_after[1]);
  // The top view exists and is a real image.
  const std::string png =
      (std::filesystem::temp_directory_path() /
       ("rir_select_" + std::to_string(::getpid()) + ".png"))
          .string();
  StatusOr<cv::Mat> image = ReadColorImage(png);
  ASSERT_TRUE(image.ok()) << image.status();
  EXPECT_GT(image->cols, 100);
  // Its record names it, for a place manifest.
  const ArtifactList& files =
      *runner.Outputs("ARTIFACTS").at(0).Get<ArtifactList>().value();
  ASSERT_EQ(files.items.size(), 1u);
  EXPECT_EQ(files.items[0].kind, "top_view");
  EXPECT_EQ(files.items[0].path, png);
  EXPECT_EQ(files.items[0].made_by, "annotation/SelectViews");
  std::filesystem::remove(png);
}

TEST_F(SelectViewsTest, MinGainAndMaxViewsStopEarlier) {
  const Rig rig = TestRig();
  const std::vector<Box> boxes = {
      Box{{2.025, -0.5, 0.6}, {2.6, 0.5, 1.4}, 1, {40, 40, 200}}};
  // Far view sees the whole face; the near one only its middle.
  const std::vector<Rigid3d> poses = {
      testing::LookAt({1.5, 0.0, 1.0}, {2.1, 0.0, 1.0}),
      testing::LookAt({0.0, 0.0, 1.0}, {2.1, 0.0, 1.0})};
  for (const char* extra : {"max_views: 1", "min_gain_voxels: 100000"}) {
    NodeRunner runner(std::string("type: annotation/SelectViews\n"
                                  "params: {voxel_size_m: 0.05, ") +
                      extra + "}");
    ASSERT_TRUE(runner.status().ok()) << runner.status();
    FeedFrames(runner, boxes, rig, poses);
    ASSERT_TRUE(runner.Run().ok());
    const ImageSelection& sel =
        *runner.Outputs("SELECTION").at(0).Get<ImageSelection>().value();
    if (std::string(extra) == "max_views: 1") {
      ASSERT_EQ(sel.images.size(), 1u);
      EXPECT_EQ(sel.images[0].tick, 1);  // the far view, larger gain
    } else {
      EXPECT_TRUE(sel.images.empty());
    }
  }
}

// Two symmetric boxes, each half the surface: a coverage target of 40 %
// stops after the first far view, 50 % is met by it exactly, 60 % needs
// the second.
TEST_F(SelectViewsTest, StopAtCoverageStopsOnceTheFractionIsSeen) {
  const Rig rig = TestRig();
  const std::vector<Rigid3d> poses = {
      testing::LookAt({0.0, -3.0, 1.0}, {2.1, -3.0, 1.0}),
      testing::LookAt({0.0, 3.0, 1.0}, {2.1, 3.0, 1.0})};
  for (const auto& [fraction, picks] :
       std::vector<std::pair<std::string, size_t>>{
           {"0.4", 1}, {"0.5", 1}, {"0.6", 2}, {"1.0", 2}}) {
    NodeRunner runner(
        "type: annotation/SelectViews\nparams: {voxel_size_m: 0.05, "
        "stop_at_coverage: " +
        fraction + "}");
    ASSERT_TRUE(runner.status().ok()) << runner.status();
    FeedFrames(runner, TwoBoxes(), rig, poses);
    ASSERT_TRUE(runner.Run().ok());
    const ImageSelection& sel =
        *runner.Outputs("SELECTION").at(0).Get<ImageSelection>().value();
    ASSERT_EQ(sel.covered_after.size(), 2u == picks ? 2u : 1u) << fraction;
    EXPECT_EQ(sel.images.size(), picks) << fraction;
    EXPECT_EQ(2 * sel.covered_after[0], sel.total_surface_voxels);
  }
}

// Occlusion: a small box hangs 1 m in front of a wall. The front view sees
// the whole wall except the box's shadow; a view from between box and wall
// sees the shadow. Voxels in the shadow project into the front view at a
// depth beyond what it measures there (the box), so they are not seen by
// it, and the second view's gain is exactly the shadow it covers. Were
// occlusion ignored, the front view would cover the shadow and the second
// view would add nothing.
TEST_F(SelectViewsTest, OccludedVoxelsAreNotSeen) {
  const Rig rig = TestRig();
  // Faces on voxel centres (5 cm voxels), as in TwoBoxes.
  const Box wall{{2.025, -1.2, 0.1}, {2.2, 1.2, 1.9}, 1, {40, 200, 40}};
  const Box occluder{{1.025, -0.15, 0.85}, {1.2, 0.15, 1.15}, 2, {40, 40, 200}};
  const Eigen::Vector3d front_eye(0.0, 0.0, 1.0), gap_eye(1.3, 0.0, 1.0);
  const std::vector<Rigid3d> poses = {
      testing::LookAt(front_eye, {3.0, 0.0, 1.0}),
      testing::LookAt(gap_eye, {3.0, 0.0, 1.0})};
  NodeRunner runner(
      "type: annotation/SelectViews\nparams: {voxel_size_m: 0.05}");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  FeedFrames(runner, {wall, occluder}, rig, poses);
  Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  const ImageSelection& sel =
      *runner.Outputs("SELECTION").at(0).Get<ImageSelection>().value();
  ASSERT_EQ(sel.images.size(), 2u);
  EXPECT_EQ(sel.images[0].tick, 0);
  EXPECT_EQ(sel.images[1].tick, 1);
  // Ground truth by ray casting: wall-face voxel centres (x = 2.025) whose
  // ray from the front eye hits the occluder, and that lie in the gap view.
  const Camera& cam = rig.cameras[0];
  const Rigid3d gap_from_world = poses[1].Inverse();
  int shadow_in_gap = 0, shadow = 0;
  for (double y = -1.175; y < 1.2; y += 0.05) {
    for (double z = 0.125; z < 1.9; z += 0.05) {
      const Eigen::Vector3d centre(2.025, y, z);
      // The ray crosses the occluder's front plane x = 1.025 inside it.
      const Eigen::Vector3d hit =
          front_eye + (centre - front_eye) * (1.025 / 2.025);
      if (std::abs(hit.y()) > 0.15 || std::abs(hit.z() - 1.0) > 0.15) continue;
      ++shadow;
      Eigen::Vector2d uv;
      if (Project(cam, gap_from_world * centre, &uv) && IsInImage(cam, uv)) {
        ++shadow_in_gap;
      }
    }
  }
  ASSERT_GT(shadow, 100);
  ASSERT_EQ(shadow_in_gap, shadow);
  const int64_t gap_gain = sel.covered_after[1] - sel.covered_after[0];
  // Voxels on the shadow's rim are a matter of nearest pixels.
  EXPECT_NEAR(static_cast<double>(gap_gain), shadow_in_gap,
              0.1 * shadow_in_gap);
  EXPECT_EQ(sel.covered_after.back(), sel.total_surface_voxels);
}

// Viewing-angle test: one oblique view of a wall. With max_view_angle_deg
// 60 it sees exactly the wall voxels whose ray to the camera is within 60
// degrees of the wall's normal (ray-cast ground truth); without the test it
// also sees the grazing part.
TEST_F(SelectViewsTest, ViewAngleTestDropsGrazingVoxels) {
  const Rig rig = TestRig();
  const Box wall{{2.025, -1.5, 0.0}, {2.2, 1.5, 2.0}, 1, {40, 200, 40}};
  const Eigen::Vector3d eye(1.0, -1.0, 1.0);
  const Rigid3d pose = testing::LookAt(eye, {2.025, 0.5, 1.0});
  std::map<std::string, int64_t> seen;
  for (const char* angle : {"60", "90"}) {
    NodeRunner runner(
        std::string("type: annotation/SelectViews\nparams: {voxel_size_m: "
                    "0.05, min_points: 1, max_view_angle_deg: ") +
        angle + "}");
    ASSERT_TRUE(runner.status().ok()) << runner.status();
    runner.SetSide("SEQUENCE", InMemorySequencePacket(
                                   rig, {RenderFrame({wall}, rig, pose, 0)})
                                   .value());
    runner.SetSide("RIG", Packet::Make(rig));
    Status run = runner.Run();
    ASSERT_TRUE(run.ok()) << run;
    seen[angle] = runner.Outputs("SELECTION")
                      .at(0)
                      .Get<ImageSelection>()
                      .value()
                      ->total_surface_voxels;
  }
  const Camera& cam = rig.cameras[0];
  const Rigid3d camera_from_world = pose.Inverse();
  int within_60 = 0;
  for (double y = -1.475; y < 1.5; y += 0.05) {
    for (double z = 0.025; z < 2.0; z += 0.05) {
      const Eigen::Vector3d centre(2.025, y, z);
      Eigen::Vector2d uv;
      if (!Project(cam, camera_from_world * centre, &uv) ||
          !IsInImage(cam, uv)) {
        continue;
      }
      // The wall's normal is -x: cos(angle) = -to_eye.x.
      const Eigen::Vector3d to_eye = (eye - centre).normalized();
      if (-to_eye.x() >= std::cos(60.0 * M_PI / 180.0)) ++within_60;
    }
  }
  ASSERT_GT(within_60, 100);
  // Rim voxels: nearest pixels, and no normal within 2 px of the border.
  EXPECT_NEAR(static_cast<double>(seen["60"]), within_60, 0.15 * within_60);
  EXPECT_GT(seen["90"], seen["60"] * 13 / 10);
}

TEST_F(SelectViewsTest, FrameWithoutPoseIsAnErrorNamingTheTick) {
  const Rig rig = TestRig();
  RigFrame frame =
      RenderFrame(TwoBoxes(), rig, testing::LookAt({0, 0, 1}, {1, 0, 1}), 7);
  frame.world_from_base.reset();
  frame.world_from_camera = {std::nullopt};
  NodeRunner runner("type: annotation/SelectViews");
  runner.SetSide("SEQUENCE", InMemorySequencePacket(rig, {frame}).value());
  runner.SetSide("RIG", Packet::Make(rig));
  Status run = runner.Run();
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("tick 7"), std::string::npos) << run;
}

}  // namespace
}  // namespace rir::annotation
