#pragma once
// Conservative propagation of a test view's labels (paper §5.3): the labels
// of recognition are first shrunk, then grown back along the image and
// depth so that boundaries follow the image, holes left by occluders that
// have gone are filled, and a new object stays unlabelled.
//
//  1. Shrink: every instance's mask is eroded with a disk of
//     `erosion_radius_px` (at 640 px image width; scaled with the width).
//     Parts the disk does not fit in (mask minus its opening: thin objects
//     and thin parts such as chair legs, farther than 2 * radius from the
//     instance's eroded interior so that the opening's cut corners are not
//     among them) keep their labels, so a thin object survives; thin
//     pieces smaller than 2 r^2 pixels together (a disk's area) are specks
//     of stray votes, not objects, and are dropped. Pixels without valid depth
//     count as inside every mask for the erosion: depth holes do not eat into a
//     mask. What is left is the hard constraint: those labels do not change.
//  2. Possible labels per pixel: an instance may take a pixel only if
//     - its colour is common on that instance's hard pixels in this view
//       (CIE Lab histogram, bins of 16 levels, smoothed over neighbouring
//       bins; the pixel's bin holds at least min_color_share of the mask).
//       The distribution is taken in the test view, not from training,
//       because the test light differs (lamps, daylight, exposure) and the
//       view's own pixels of the object see the same light;
//     - its surface normal is common among them (the object library's
//       sphere bins, camera frame, smoothed; at least min_normal_share), a
//       pixel without a normal (at a depth edge) passes this test;
//     - for a movable instance with a box (the object library's), its 3D
//       point lies in the posed box grown by box_margin_m: the recognised
//       pose when the object was recognised, else its training pose;
//     - for an unmovable instance, the point is not in known-free space
//       (LabelFrame's free_space: the keyframes saw through it), since
//       structure that does not move cannot be where training saw nothing.
//  3. Grow: a max-heap of unlabelled pixels (valid depth) next to labelled
//     ones, keyed by the similarity to the labelled neighbour they would
//     take the label from, a neighbour's key raised (increase-key,
//     boost::heap's mutable d-ary heap) when a more similar neighbour gets
//     labelled. Similarity is the smallest of the three margins
//     1 - step / max_step for colour (mean absolute BGR), normal angle and
//     relative depth; it stops when the best key is below min_similarity.
//     4-connected, so growth stays connected to the hard labels.

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <set>

#include "engine/runtime/status.h"
#include "engine/vision/place/object_library.h"
#include "engine/vision/types.h"

namespace rir::recognition {

struct PropagationOptions {
  double erosion_radius_px = 5.0;  // at 640 px width (the paper's disk)
  double min_color_share = 0.01;
  double min_normal_share = 0.01;
  double box_margin_m = 0.01;         // as LabelFrames' object mask
  double max_color_step = 24.0;       // mean |BGR| between neighbours
  double max_normal_step_deg = 30.0;  // normal angle between neighbours
  double max_depth_step = 0.02;       // |dz| / z between neighbours
  double min_similarity = 0.0;        // stop below this key
  Status Check() const;
};

// A movable instance's box, posed in the world of the test run.
struct PosedBox {
  Rigid3d world_from_object;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

// What the place says about the instances of a view.
struct PropagationPriors {
  std::map<int32_t, PosedBox> boxes;  // movable ids with a box
  std::set<int32_t> unmovable;        // ids of unmovable structure
};

struct PropagationStats {
  int64_t input_pixels = 0;   // labelled before
  int64_t hard_pixels = 0;    // kept by the erosion (thick interiors)
  int64_t thin_pixels = 0;    // kept as thin (mask minus opening)
  int64_t speck_pixels = 0;   // thin but under 2 r^2 px together: dropped
  int64_t grown_pixels = 0;   // labelled by growth
  int64_t output_pixels = 0;  // labelled after
  void Add(const PropagationStats& o);
};

// `labels` CV_32SC1 instance ids (0 = none) of `image`'s view;
// `free_space` CV_8UC1 (1 = known free) of the same size, or empty.
// Returns the new label map. Errors: images of another size or type than
// the camera's.
StatusOr<cv::Mat> PropagateConservatively(
    const Camera& camera, const Rigid3d& world_from_camera,
    const RgbdImage& image, const cv::Mat& labels, const cv::Mat& free_space,
    const PropagationPriors& priors, const PropagationOptions& options,
    PropagationStats* stats);

// The erosion disk's radius for an image `width_px` wide.
int ErosionRadiusPx(const PropagationOptions& options, int width_px);

}  // namespace rir::recognition
