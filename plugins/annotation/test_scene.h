#pragma once
// A tiny ray-cast scene for the annotation tests: axis-aligned boxes with
// instance ids and colours, seen by one pinhole camera "cam0" whose
// base_from_camera is the identity (so world_from_base = world_from_camera).
// Exact depth, labels and a mild colour texture, with known ground truth.
// And the fixture the node tests share.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "engine/runtime/node_runner.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/types.h"

namespace rir::annotation::testing {

struct Box {
  Eigen::Vector3d min_m, max_m;
  int32_t id = 0;  // ground-truth instance id (> 0)
  cv::Vec3b color_bgr{128, 128, 128};
};

// 160 x 120, fx = fy = 120, principal point at the centre, depth 0.1..10 m.
Rig TestRig();

// Camera at `eye` looking at `target` with world z up (image rows down).
Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

// Renders the boxes into frame `tick` (depth 0 and label 0 where no box is
// hit), ground-truth pose and labels filled.
RigFrame RenderFrame(const std::vector<Box>& boxes, const Rig& rig,
                     const Rigid3d& world_from_camera, int64_t tick);

// The instance table the annotation tests give their boxes: ids 1 and 2
// "storage_box" (two of one category), 3 "coffee_mug", 10 "wall".
InstanceTable BoxesTruth();

// The fixture of the annotation node tests: loads librir_annotation.so once
// per suite (so that NodeRunner finds the nodes) and, constructed with a
// scratch name, gives each test a fresh empty folder dir_ =
// <tmp>/<scratch_name>_<pid>, removed after the test.
class AnnotationNodeTest : public ::testing::Test {
 protected:
  AnnotationNodeTest() = default;
  explicit AnnotationNodeTest(std::string scratch_name);

  static void SetUpTestSuite();
  void SetUp() override;
  void TearDown() override;

  std::filesystem::path dir_;  // empty without a scratch name

 private:
  std::string scratch_name_;
};

// The inputs of a place-model builder node (place/SelectKeyframes,
// place/DenseCloud, background/BuildBackground, objects/BuildLibrary) for
// frames held in memory.
//
// The trajectory: the frames' ground-truth base poses, except for the ticks
// in `unplaced` (those frames get no pose, as SfM leaves them out).
Trajectory TrajectoryWithout(const std::vector<RigFrame>& frames,
                             const std::vector<int64_t>& unplaced);
// Writes the ground-truth label maps of the frames with ticks in `ticks`
// (every camera that has one) to DIR/labels/<camera>/NNNNNN.png and
// `instances` to DIR/instances.yaml, and returns their records as
// annotation/PropagateLabels emits them (kinds labels, instances). Fails
// the test on a write error.
ArtifactList WriteLabelFiles(const Rig& rig,
                             const std::vector<RigFrame>& frames,
                             const std::vector<int64_t>& ticks,
                             const InstanceTable& instances,
                             const std::filesystem::path& dir);
// Sets the side inputs SEQUENCE, RIG, TRAJECTORY and LABELS of `runner`.
void FeedBuilder(NodeRunner& runner, const Rig& rig,
                 const std::vector<RigFrame>& frames,
                 const Trajectory& trajectory, const ArtifactList& labels);

}  // namespace rir::annotation::testing
