#pragma once
// Keyframes of a place: the few whole rig frames of the training sequence
// that together see (almost) all of its surface, with colour, depth,
// propagated labels and the training trajectory's (SfM) pose. Testing warps
// from them instead of from the whole training sequence (design §1 step 6,
// §6); KeyframeIndex (keyframe_index.h) finds those overlapping a view.
//
// Selection (SelectKeyframes): the surface voxels of the fused depth of all
// training images and the voxels each image sees (occlusion-aware,
// engine/vision/labels/visibility.h, as annotation/SelectViews). A rig
// frame sees the union of its cameras' sets. Greedy set cover over rig
// frames: pick the frame adding the most not-yet-covered voxels until the
// covered share of the coverable voxels (those some frame sees) reaches
// coverage_target, max_keyframes are picked, or no frame adds a voxel.
// Gains only shrink as coverage grows (submodular), so a lazy priority
// queue re-evaluates only the top candidate; ties go to the smaller tick.
//
// Storage (WriteKeyframes): PLACE/keyframes/ is a rig sequence (design §5,
// written atomically by RigSequenceWriter, opened by rir's own reader):
//   rig.yaml           the rig of the views (SfM's calibrated rig)
//   frames.txt         keyframes as ticks 0, 1, ... (training order) with
//                      their training timestamps
//   groundtruth.txt    world_from_base of each keyframe from the training
//                      trajectory (SfM): the pose testing uses
//   <camera>/color|depth/NNNNNN.png, labels/<camera>/NNNNNN.png (the
//                      propagated labels; an image without a map has none)
//   instances.yaml     the place's instance table
//   keyframes.yaml     format rir.keyframes version 1: per keyframe its
//                      training tick, plus the selection's parameters and
//                      coverage (the writer renumbers ticks 0, 1, ...)

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/labels/visibility.h"
#include "engine/vision/place/keyframe_cache.h"
#include "engine/vision/types.h"

namespace rir {

class PlaceLabels;

struct KeyframeSelectionOptions {
  // 2 cm: a few pixels' footprint at the rig's working depth (570 px focal:
  // 1 px = 3.5 mm at 2 m), fine enough that a surface patch counts as seen
  // only when a keyframe images it, coarse enough to smooth depth noise.
  double voxel_size_m = 0.02;
  int min_points = 6;    // points a surface voxel holds (SelectViews' rule)
  int pixel_stride = 2;  // back-projection stride of the surface pass
  VisibilityOptions visibility;
  bool drop_seen_through = true;  // voxels looked through more than seen
  // 0.995: the last picks of a greedy cover add a few noisy voxels each.
  double coverage_target = 0.995;
  int64_t max_keyframes = 0;  // 0: no limit
  // Decode the next rig frame on a second thread while the current one is
  // processed (same selection; false: one thread, for comparison).
  bool read_ahead = true;
  // Decoded depth images kept from the surface pass for the seen-set pass,
  // up to this many MiB (float depth: 1.2 MB per 640x480 image; the
  // kitchen's 1680 images take 2 GB); frames past it are decoded again.
  // Decoding is most of the selection's time. Same selection either way.
  double depth_cache_mb = 4096;
};

struct KeyframeSelection {
  std::vector<int64_t> frames;         // FrameViews frame indices, pick order
  std::vector<int64_t> ticks;          // their training ticks
  std::vector<int64_t> covered_after;  // covered voxels after each pick
  int64_t surface_voxels = 0;
  int64_t coverable_voxels = 0;  // seen by some frame, not dropped
  int64_t candidate_frames = 0;  // placed rig frames
  double coverage() const;       // covered / coverable of the last pick
  // Wall time of the stages (profiling; keyframes_bench reports them):
  // waiting for frames to be read and decoded, the surface pass, the
  // seen-set pass and the greedy cover.
  double read_s = 0, surface_s = 0, visible_s = 0, greedy_s = 0;
  int64_t cached_frames = 0;  // not decoded again for the second pass
};

// Greedy keyframe choice over the placed rig frames of `views` (reads every
// frame twice). Fails naming the frame whose images do not fit the rig.
StatusOr<KeyframeSelection> SelectKeyframes(
    const FrameViews& views, const KeyframeSelectionOptions& options);

struct KeyframeWriteStats {
  int64_t images = 0;
  int64_t labelled_images = 0;
};

// Writes `selection` to `dir` (see above; `overwrite` replaces an existing
// keyframe folder). Labels come from `labels` (images without a map get
// none); with labels == nullptr, from the frames' ground truth (datasets
// and simulator without a trained place). `made_by` goes to keyframes.yaml.
StatusOr<KeyframeWriteStats> WriteKeyframes(
    const std::string& dir, const FrameViews& views,
    const KeyframeSelection& selection, const PlaceLabels* labels,
    const KeyframeSelectionOptions& options, const std::string& made_by,
    bool overwrite);

// What keyframes.yaml states, without reading images (`rir place info`).
struct KeyframeSummary {
  int64_t keyframes = 0;
  int64_t images = 0;           // keyframes x cameras
  int64_t labelled_images = 0;  // with a label map
  int num_cameras = 0;
  int width = 0, height = 0;  // of the first camera
  double voxel_size_m = 0, coverage_target = 0, coverage = 0;
  int64_t candidate_frames = 0;  // training rig frames considered
  std::string made_by;
};

struct Keyframe {
  int64_t tick = 0;           // in keyframes/ (0, 1, ...)
  int64_t training_tick = 0;  // in the training sequence
  double timestamp_s = 0;
  Rigid3d world_from_base;  // training trajectory (SfM)
  // The images of a set built in memory (tests, tools). Empty in a set
  // read by LoadKeyframes, which reads them on demand: use
  // KeyframeSet::Images, which serves both.
  KeyframeImages pixels;
};

struct KeyframeSet {
  std::string dir;
  Rig rig;
  InstanceTable instances;
  std::vector<Keyframe> frames;
  KeyframeSummary summary;
  // Set by LoadKeyframes: reads the images from `dir` on demand and keeps
  // the most recently used within its budget. Null for a set in memory.
  std::shared_ptr<KeyframeImageCache> cache;

  Rigid3d WorldFromCamera(size_t frame, size_t camera) const;
  // Keyframe `frame`'s images: from `cache` when the set has one (errors
  // name the file that cannot be read), else `frames[frame].pixels`
  // (the pointer then does not own them: the set must outlive it).
  StatusOr<std::shared_ptr<const KeyframeImages>> Images(size_t frame) const;
};

// Reads keyframes.yaml, checking format and version. Errors name the file.
StatusOr<KeyframeSummary> ReadKeyframeSummary(const std::string& dir);

struct KeyframeLoadOptions {
  // Decoded keyframe images kept in memory, MiB (keyframe_cache.h): a
  // 640x480 rig frame of four cameras takes 13 MB decoded (colour, float
  // depth, int32 labels), the kitchen's 40 keyframes 0.5 GB. 4 GiB holds
  // about 300 of them; a larger place reads the others again when a view
  // needs them. <= 0: no limit.
  double cache_mb = 4096;
  // Applied to each keyframe's images once decoded (e.g. the test phase's
  // depth hole filling), before the cache keeps them.
  std::function<void(KeyframeImages*)> prepare;
};

// Opens the folder and reads every keyframe once (in parallel), so that a
// missing, corrupt or mismatched file fails here, naming the file; the
// cache then holds the most recently read within its budget and reads the
// others on demand. Fails naming the file when keyframes.yaml or any file
// of the rig sequence is missing, corrupt or of another version, and when
// keyframes.yaml and frames.txt disagree.
StatusOr<KeyframeSet> LoadKeyframes(const std::string& dir,
                                    const KeyframeLoadOptions& options = {});

// A keyframe added after training: a test frame whose labels a human
// answered (rir place fold). `source_tick` is its tick in the test
// sequence, recorded in keyframes.yaml (training_tick -1, answered_tick).
struct AddedKeyframe {
  int64_t source_tick = 0;
  Rigid3d world_from_base;        // the test run's refined pose
  std::vector<RgbdImage> images;  // per rig camera
  std::vector<cv::Mat> labels;    // per camera CV_32SC1; empty: none
};

// Rewrites DIR (a keyframe folder) with its keyframes followed by `added`
// and `instances` as its instance table: a new folder written beside it and
// moved into place (RigSequenceWriter), so a failure leaves the old one.
// The added frames' timestamps continue the last keyframe's (1 s apart;
// frames.txt needs them increasing). Errors name the folder.
Status AppendKeyframes(const std::string& dir,
                       const std::vector<AddedKeyframe>& added,
                       const InstanceTable& instances,
                       const std::string& made_by);

}  // namespace rir
