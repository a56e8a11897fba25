#pragma once
// The images of a rig-frame sequence with their camera poses, as the
// nodes of the second pass (annotation, place model) see them. The frames come
// from the SEQUENCE side input (rir.FrameSequence,
// engine/vision/io/frame_sequence.h: a source's re-readable handle, one frame
// read at a time when a node needs its images); only the poses of all images
// are kept, so memory does not grow with the number of frames (the tea area has
// 21,175 rig frames). These nodes need SfM's trajectory, which exists only
// after the stream ended: the sequence is their second pass over the frames.
// Poses come from a trajectory side input (world_from_base, e.g. SfM's,
// interpolated at the frame timestamp) when one is connected, else from the
// sequence's ground truth (datasets, simulator).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/runtime/ports.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/types.h"

namespace rir {

// A frame with a trajectory connected takes the trajectory's pose
// interpolated at its timestamp under the rule of kMaxTrajectoryGapS
// (annotation_types.h: SfM leaves frames it cannot place out of its
// trajectory, and a pose made up from distant neighbours would warp labels
// wrongly). A frame without such a pose is *unplaced*: it
// has no views, every node skips it and says how many it skipped.

struct View {
  ImageKey key;
  const Camera* camera = nullptr;  // owned by FrameViews::rig
  Rigid3d world_from_camera;
  int64_t index = 0;  // frame index into FrameViews::sequence
  // The pose is interpolated between two trajectory poses (the frame has
  // none of its own); false for ground-truth poses.
  bool interpolated = false;
};

// The images of one view, kept alive by `frame`.
struct ViewImages {
  std::shared_ptr<const RigFrame> frame;
  const RgbdImage* image = nullptr;
  const LabelMap* truth = nullptr;  // ground-truth labels, or nullptr
};

struct FrameViews {
  FrameViews() = default;
  // Views point into `rig`: moving keeps them valid, copying would not.
  FrameViews(const FrameViews&) = delete;
  FrameViews& operator=(const FrameViews&) = delete;
  FrameViews(FrameViews&&) = default;
  FrameViews& operator=(FrameViews&&) = default;

  Rig rig;                                        // the RIG input
  std::string sequence_port = "SEQUENCE";         // named in errors
  std::shared_ptr<const FrameSequence> sequence;  // the SEQUENCE input
  std::vector<View> views;  // by (tick, camera), placed only
  std::vector<std::string> camera_names;
  int64_t num_frames = 0;               // frames read, placed or not
  std::vector<int64_t> unplaced_ticks;  // frames without a pose, ascending
  // True when frame `tick` exists but has no trajectory pose.
  bool IsUnplaced(int64_t tick) const;
  // The view of `key`, or nullptr.
  const View* Find(const ImageKey& key) const;
  // The images of `view`. Reads the frame from the sequence unless it is
  // the frame of the previous call (iterate views in order to read every
  // frame once); fails naming the frame when its images do not match the
  // rig. Not thread-safe (the nodes using it are serial).
  StatusOr<ViewImages> Load(const View& view) const;

 private:
  mutable std::shared_ptr<const RigFrame> last_frame_;
  mutable int64_t last_index_ = -1;
};

// The ports CollectViews reads, declared once for every node that uses it.
// A node reading two sequences (test frames and training frames) declares a
// second ViewPortSet with its own names (e.g. TRAIN_SEQUENCE).
struct ViewPortSet {
  SideIn<FrameSequence> sequence;
  SideIn<Rig> rig;
  SideIn<Trajectory> trajectory;  // optional
};

struct ViewPorts {
  static constexpr SideIn<FrameSequence> kSequence{
      "SEQUENCE",
      "the frames of the place (a source's SEQUENCE), read one at a time"};
  static constexpr SideIn<Rig> kRig{"RIG",
                                    "the rig the frames were taken with"};
  static constexpr SideIn<Trajectory> kTrajectory{
      "TRAJECTORY",
      "world_from_base per frame (e.g. SfM); unconnected: the frames' "
      "ground-truth poses",
      kOptionalPort};
};
inline constexpr ViewPortSet kViewPorts{ViewPorts::kSequence, ViewPorts::kRig,
                                        ViewPorts::kTrajectory};

// Reads ports SEQUENCE (side rir.FrameSequence), RIG (side rir.Rig, the
// cameras the views use: SfM's calibrated rig or the sequence's) and
// TRAJECTORY (optional side rir.Trajectory). With TRAJECTORY, frames
// without a pose there are unplaced: left out of `views`, listed in
// `unplaced_ticks`, and reported on `ctx` (counter `unplaced_frames`, a
// node status and a line on stderr naming the first ticks). Fails when no
// frame is placed, when a frame has no pose at all (no TRAJECTORY and no
// ground truth), and when RIG's cameras are not the sequence's (names, in
// order).
// With `ports`, the same on those ports (errors name them).
StatusOr<FrameViews> CollectViews(NodeContext& ctx,
                                  const ViewPortSet& ports = kViewPorts);

// Reports the images of input `what` (e.g. "ANNOTATIONS") that a node
// skipped because their frames are unplaced: counter
// `skipped_unplaced_images`, and when there are any a node status and a
// stderr line naming them ("ANNOTATIONS: skipped 2 images of unplaced
// frames: cam0/000000, cam1/000000").
void ReportSkippedImages(NodeContext& ctx, const std::string& what,
                         const std::vector<ImageKey>& keys,
                         const FrameViews& views);

// Adds the ports of `ports` to a node contract: its rig and trajectory
// must descend from the source of its sequence (`rir validate` checks the
// lineage).
void AddViewPorts(NodeContract& c, const ViewPortSet& ports = kViewPorts);

}  // namespace rir
