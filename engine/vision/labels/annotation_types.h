#pragma once
// Payload types of the annotation stage (paper §4.4) and of the label
// metric (§7), shared by the annotation and evaluation plugins:
//  - ImageKey:       one image of a run: (tick, camera index of the rig);
//  - ImageSelection: images chosen for human annotation, in pick order;
//  - LabelMapSet:    label maps of many images plus the instance table that
//                    gives their ids a category (propagated labels, ground
//                    truth, recognition results);
//  - AnnotationSet:  LabelMe documents of annotated images (labelme.h) plus
//                    the place's category list.

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/packet.h"
#include "engine/runtime/status.h"
#include "engine/runtime/type_registry.h"
#include "engine/vision/types.h"

namespace rir {

// A frame takes a trajectory's pose interpolated at its timestamp only when
// it lies between the trajectory's first and last pose and at most this many
// seconds from the nearer neighbour (Trajectory::Interpolate's max_gap_s);
// otherwise it is unplaced. SfM leaves
// frames it cannot place out of its trajectory; a pose made up from distant
// neighbours would warp labels wrongly. Nor is it interpolated between
// neighbours that differ by more than kMaxTrajectoryTurnDeg in rotation: a
// rig turning on the spot (the simulator's scans turn 90 degrees a frame)
// is not sampled densely enough, and slerp across such a turn makes up a
// heading the rig never had. 30 degrees is ten frames of a 90 deg/s turn at
// 30 fps. The annotation nodes, ReadSfm, the place model and
// evaluation/LabelMetrics share this rule.
inline constexpr double kMaxTrajectoryGapS = 0.2;
inline constexpr double kMaxTrajectoryTurnDeg = 30.0;
// The pose of a frame at `timestamp_s` under this rule, or nullopt
// (unplaced).
inline std::optional<Rigid3d> PlacedPose(const Trajectory& trajectory,
                                         double timestamp_s) {
  return trajectory.Interpolate(timestamp_s, kMaxTrajectoryGapS,
                                kMaxTrajectoryTurnDeg);
}

struct ImageKey {
  int64_t tick = 0;
  int camera = 0;  // index into the rig's cameras
  bool operator<(const ImageKey& o) const {
    return tick != o.tick ? tick < o.tick : camera < o.camera;
  }
  bool operator==(const ImageKey& o) const {
    return tick == o.tick && camera == o.camera;
  }
};

// "cam0/000012" style name for messages and file names.
std::string ImageKeyName(const ImageKey& key,
                         const std::vector<std::string>& camera_names);

struct ImageSelection {
  std::vector<ImageKey> images;  // in the order they were picked
  // Surface voxels seen after each pick (same length as images).
  std::vector<int64_t> covered_after;
  int64_t total_surface_voxels = 0;  // seen by all images together
};

struct LabelMapSet {
  std::vector<std::string> camera_names;  // rig order, for file names
  std::map<ImageKey, cv::Mat> ids;        // CV_32SC1, 0 = no label
  InstanceTable instances;                // category of every id used
};

// Result of instance association (§4.4): which global instance every
// polygon group of every annotated image belongs to.
struct InstanceAssociation {
  std::vector<std::string> camera_names;
  // image -> local id (RasterizeLabelMe order) -> global id of `instances`
  std::map<ImageKey, std::map<int32_t, int32_t>> local_to_global;
  InstanceTable instances;     // global ids 1.., category, movable
  int64_t accepted_pairs = 0;  // polygon pairs linked across images
  int64_t image_pairs = 0;     // image pairs with overlapping views
};

}  // namespace rir

RIR_DECLARE_TYPE_KEY(rir::InstanceAssociation, "rir.InstanceAssociation");
RIR_DECLARE_TYPE_KEY(rir::ImageSelection, "rir.ImageSelection");
RIR_DECLARE_TYPE_KEY(rir::LabelMapSet, "rir.LabelMapSet");

namespace rir {

// Writes `set` the way design §5 stores labels: DIR/labels/<camera>/
// NNNNNN.png (16-bit, NNNNNN = tick) and DIR/instances.yaml. Atomic per
// file. Ids outside [0, 65535] fail naming the image.
Status WriteLabelMapSet(const LabelMapSet& set, const std::string& dir);

// local_to_global.yaml: per image its camera, tick and the map, e.g.
//   images:
//     - {camera: cam0, tick: 5, local_to_global: {1: 3, 2: 1}}
Status WriteLocalToGlobal(const InstanceAssociation& association,
                          const std::string& path);

// Registers rir.ImageSelection, rir.LabelMapSet, rir.InstanceAssociation
// and rir.AnnotationSet
// (labelme.h) with `registry`. Idempotent.
Status RegisterAnnotationTypes(TypeRegistry& registry);

}  // namespace rir
