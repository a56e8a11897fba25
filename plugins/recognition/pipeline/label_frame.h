#pragma once
// Labelling one localised rig frame (paper §5.1-5.2): every test pixel
// gets the instance id of the place that most evidence gives it, or 0.
//
// Evidence, accumulated as votes per pixel (the paper's rule: the label
// with the most votes wins; a tie leaves 0):
//  1. Keyframe warps (background subtraction and movable objects that
//     stayed): the `max_keyframes` keyframe images most overlapping each
//     test view are looked up at the test pixels' 3D points
//     (LookUpSourcePixels: the point must be where the keyframe saw a
//     surface, within max_relative_depth_diff), and the keyframe's label
//     votes when the colours agree within max_color_diff. With
//     correct_lighting, the keyframe colour is first multiplied per channel
//     by the local gain between the two images (ratio of their box-filtered
//     colour sums over the pixels both see, `lighting_window` wide): lamps,
//     daylight, exposure and white balance change the light smoothly and
//     multiplicatively, while an object that is not the keyframe's changes
//     the colour locally. A moved object's new place and a new object in
//     front of known surfaces fail the depth test; the surface behind a
//     moved object's old place, seen now, fails it too (the keyframe saw
//     the object there).
//  2. Object recognition (§5.2): the lifted SIFT keypoints of the pixels
//     item 1 left unlabelled are matched (k = 2, ratio test) against the
//     object library's index; per object cluster with at least
//     min_object_inliers matches, 3-point RANSAC (AlignCorrespondences)
//     gives world_from_cluster now, hence the object's motion since
//     training and its posed box. Look-alike objects (twins) matched to
//     the same place are told apart by position: the one that moved least
//     since training keeps the match. The object's mask is every pixel
//     whose measured 3D point lies inside its posed box (grown by
//     box_margin_m): the model's projection checked against the measured
//     depth, less the pixels where a keyframe saw unmovable structure at
//     their depth (background subtraction comes first: the floor a box
//     frame cuts is not the object). A mask pixel gets object_votes votes for
//     the object. A recognised motion of more than stay_max_moved_m (0 by
//     default: any) of an object that item 1 labels at its training place
//     (stay_min_share of the frame) is dropped: an object is in one place,
//     repeated texture (cabinet doors) gives consistent wrong matches, and
//     the box mask of an object the warps already explain paints over
//     what stands in its box.
//  3. With `background` kRender or kBoth, the background model (OctoMap,
//     background_render.h) rendered into the view: where the rendered
//     depth agrees with the test depth (max_relative_depth_diff) and the
//     leaf's mean colour with the test colour (max_color_diff, after the
//     same lighting gain), the rendered instance gets render_votes votes.
//     kRender takes the unmovable labels from the render alone (the
//     keyframes then vote only for movable objects that stayed); kBoth
//     counts both.
// Then the per-pixel decision. Last, known-free space: a test point that
// more warped keyframes saw through than saw, or, with the background
// model and model_free_space, a pixel left unlabelled, where no keyframe
// saw a surface, in front of the rendered structure, whose 3D point the
// model knows free (BackgroundModel::Query
// with free_margin_voxels: the voxel and its neighbours all carved in training,
// none occupied) is a new or moved object's. Only unlabelled pixels are asked
// (every free_step_px-th in each direction, the answer kept for its block):
// they are what propagation may grow into and what annotation requests cover.

#include <string>
#include <vector>

#include "engine/vision/features/pairwise_alignment.h"
#include "engine/vision/features/sift.h"
#include "engine/vision/place/background_render.h"
#include "plugins/recognition/pipeline/test_place.h"

namespace rir::recognition {

// Where background subtraction's unmovable labels come from (item 1 / 3).
enum class BackgroundSource { kKeyframes, kRender, kBoth };

struct LabelFrameOptions {
  BackgroundSource background = BackgroundSource::kBoth;
  int render_votes = 1;
  int max_keyframes = 8;  // keyframe images warped per test camera
  double max_relative_depth_diff = 0.03;  // as PropagateLabels
  double max_color_diff = 40.0;           // mean abs BGR, as PropagateLabels
  bool correct_lighting = true;
  // Gain window, as a fraction of the image width (0.1: 64 px at 640).
  double lighting_window = 0.1;
  int min_votes = 1;
  bool recognize_objects = true;
  double object_ratio = 0.8;          // Lowe's ratio against the library
  int min_object_inliers = 12;        // = the library's min_cluster_points
  double object_max_error_m = 0.015;  // RANSAC inlier distance
  double box_margin_m = 0.01;
  int object_votes = 4;  // votes a recognised object's mask pixel gets
  // A recognised object that the warps label at its training place on at
  // least this share of the frame's pixels stayed there: a recognised
  // motion of more than stay_max_moved_m is dropped (item 2). 0: every
  // such recognition is dropped, the warps explain the object (§5.2
  // recognises the foreground the warps leave).
  double stay_min_share = 0.005;
  double stay_max_moved_m = 0.0;
  bool model_free_space = true;  // needs `background` (not kKeyframes)
  int free_margin_voxels = 1;
  int free_step_px = 2;
};

struct RecognizedObject {
  int32_t id = 0;
  std::string category;
  int camera = 0;   // rig camera whose keypoints matched
  int cluster = 0;  // index into the object's clusters
  int matches = 0, inliers = 0;
  double rmse_m = 0;
  Rigid3d world_from_object;  // posed box frame (object frame) now
  Rigid3d now_from_training;  // the object's motion since training (world)
  double moved_m = 0;         // box centre now vs at training
  int64_t mask_pixels = 0;    // over all cameras
};

struct FrameLabelling {
  std::vector<cv::Mat> labels;  // per camera, CV_32SC1 instance ids
  // Per camera, CV_8UC1: 1 where the test point lies in known-free space
  // (above: keyframes and background model): a new or moved object, never
  // unmovable structure.
  std::vector<cv::Mat> free_space;
  int64_t free_pixels = 0;        // of free_space, all cameras
  int64_t model_free_pixels = 0;  // of them, set by the background model
  std::vector<RecognizedObject> objects;
  int64_t background_pixels = 0;  // labelled unmovable by the warp
  int64_t stayed_pixels = 0;      // labelled movable by the warp
  int64_t object_pixels = 0;      // labelled by a recognised object
  int64_t unlabelled_pixels = 0;  // valid depth, no label
  // Recognitions dropped because the warps saw the object stay.
  int64_t contradicted_objects = 0;
  double warp_s = 0, objects_s = 0;  // stage times (wall)
};

// `background` is the place's rendered background model, required when
// options.background is not kKeyframes (else an error).
StatusOr<FrameLabelling> LabelFrame(
    const TestPlace& place, const std::vector<RgbdImage>& images,
    const std::vector<LiftedFeatures>& features, const Rigid3d& world_from_base,
    const LabelFrameOptions& options,
    const BackgroundRenderer* background = nullptr);

// Item 2's stay check: per object of `objects`, 1 when the warps' labels
// (`warped`, per camera, CV_32SC1) hold its id on at least
// options.stay_min_share of all their pixels and its recognised motion
// exceeds options.stay_max_moved_m (the recognition is then dropped).
std::vector<uint8_t> ContradictedByStay(
    const std::vector<cv::Mat>& warped,
    const std::vector<RecognizedObject>& objects,
    const LabelFrameOptions& options);

// Known-free space from the background model (header, last paragraph):
// sets `free_space` (CV_8UC1, the depth's size) at the unlabelled pixels of
// `labels` whose 3D point `model` knows free, one query per
// options.free_step_px block, and returns how many it set that were not
// set before. Pixels where `keyframe_surface` (CV_8UC1 or empty) is set
// are not asked: more keyframes saw a surface there than saw through it,
// newer evidence than the model (keyframes a fold added). With
// `rendered_depth` (the model's render, CV_32FC1, 0 = nothing; or empty),
// only points in front of a rendered surface by more than the depth
// agreement (max_relative_depth_diff) and the margin are asked: rays that
// graze a wall carve some of its own voxels, and where nothing renders the
// model holds no structure to trust its free voxels by.
int64_t MarkModelFreeSpace(const BackgroundModel& model, const Camera& camera,
                           const Rigid3d& world_from_camera,
                           const cv::Mat& depth, const cv::Mat& labels,
                           const cv::Mat& keyframe_surface,
                           const cv::Mat& rendered_depth,
                           const LabelFrameOptions& options,
                           cv::Mat* free_space);

// The local gain that maps `source_color` to `target_color` (CV_8UC3, one
// size) per channel over the pixels `seen` (CV_8UC1): the ratio of the two
// colours' sums over the seen pixels of the window_px square around a
// pixel, +8 in both sums (a window with only a few dark pixels seen keeps a
// gain near 1; one with none keeps 1). The light changes over tens of
// pixels, so the sums are taken per block of kGainBlockPx x kGainBlockPx
// pixels and the window in whole blocks (window_px / kGainBlockPx, odd):
// CV_32FC3 of ceil(size / kGainBlockPx), the gain of pixel (u, v) at
// (u / kGainBlockPx, v / kGainBlockPx). A sixteenth of the box filtering of
// a per-pixel gain, and no full-size float images.
inline constexpr int kGainBlockPx = 4;
cv::Mat LightingGain(const cv::Mat& target_color, const cv::Mat& source_color,
                     const cv::Mat& seen, int window_px);

}  // namespace rir::recognition
