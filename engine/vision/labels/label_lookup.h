#pragma once
// Backward label transfer between two RGB-D views ("inverse warp"): the
// annotated image's label at the place where each target pixel's own 3D
// point lands in it. Label propagation and instance association use it.
//
// Why not the forward warp (engine/vision/geometry/warp.h): both images of a
// pair have depth, so the target pixel's surface point is known exactly and
// only has to be looked up in the source. Splatting the source instead lets the
// nearest of several overlapping square footprints win a target pixel, so
// on slanted surfaces (walls and floors seen obliquely) the winner is a
// source point up to a footprint away: its depth misses the target's by
// more than 3 % and its colour is that of another texel, and footprints
// capped at 4 px leave holes where the target is much nearer. On the office
// (GT poses, every 3rd frame, 33 views) that lost 74 % of the pixels the
// propagation left unlabelled although an annotated view saw them with
// agreeing depth and colour (plugins/annotation/README.md, "Propagation").
//
// Contract, per target pixel (v, u) with valid depth d (> 0, finite):
//  - X = world_from_target * BackProject(target, u, v, d), in the source
//    frame p = source_from_world * X, z = p.z;
//  - z in [source.depth_min_m, source.depth_max_m] and the nearest source
//    pixel n of the projection inside the image;
//  - the source sees the point: the source depth ds at n is valid and
//    |ds - z| <= max_relative_depth_diff * min(z, d) (same surface: not
//    occluded in the source, not a moved object; relative to the nearer
//    view, so a far source cannot pass off a surface 10 cm in front of the
//    point as the point); ds is interpolated bilinearly when
//    the four source pixels around the projection lie within 15 % of each
//    other (one surface: a floor seen at a grazing angle changes depth by
//    several percent a pixel), else it is n's own. When n has no depth,
//    the closest of n's eight neighbours whose own depth agrees stands for
//    n (sparse depth: the APC's registered depth has one valid pixel in
//    every 2x2). Call the chosen pixel m;
//  - the source faces the point's surface: with the target pixel's unit
//    normal n (target.normals, or SurfaceNormals of the target depth;
//    surface_normals.h), the point fails when the source centre lies
//    behind its plane by more than sin 3 degrees of the way from the point
//    while the target lies in front by more than sin 11.5 degrees (the two
//    faces of a wall between two rooms have the same depth; only this tells
//    them apart). Without a normal (0, 0, 0) the point passes;
//  - with both colours given: mean absolute BGR difference between the
//    target pixel and m <= max_color_diff;
//  - with source_facing and the source's normals given: the same facing
//    test with the roles swapped, the source's normal at m and the target
//    camera (which must not lie behind the surface the source saw); the
//    two normals' noise is independent, so a point of a wall's other face
//    that one view's noisy normal lets through, the other's stops;
//  - with both views' normals given and max_normal_angle_deg < 180: the
//    angle between the target pixel's normal and the source's normal at m
//    (both turned into one frame) <= max_normal_angle_deg; a zero normal
//    passes. One point of one surface has one normal, whereas depth alone
//    passes the points of a surface just behind the corner the source sees
//    (a wall of the next room behind the corner of a wall with no
//    thickness, or one 3 % of the depth away).
// Where all hold, out(v, u) = source label at m (possibly 0); every other
// pixel is 0. Geometry agrees exactly with "the source sees this
// point", so the result depends neither on the source's sampling density
// nor on the viewing angle.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/geometry/warp.h"
#include "engine/vision/types.h"

namespace rir {

struct LookupOptions {
  double max_relative_depth_diff = 0.03;  // |ds - z| / z, > 0
  double max_color_diff = 40.0;           // mean abs BGR, 0..255
  double max_normal_angle_deg = 180.0;    // (0, 180]; 180: no normal test
  bool source_facing = false;             // the facing test with roles swapped
};

// One view: camera, pose, depth (CV_32FC1 metres, camera size), colour
// (CV_8UC3 of the same size, or empty: no colour test), for sources labels
// (CV_32SC1 of the same size) and normals (SurfaceNormals of the depth,
// CV_32FC3 of the same size). A target's normals serve the facing test
// (empty: each call computes them, so a caller looking up many sources into
// one target computes them once); a source's, the normal test of
// LookUpLabels (empty: no normal test).
struct LookupView {
  const Camera* camera = nullptr;
  Rigid3d world_from_camera;
  cv::Mat depth_m, color, labels, normals;
};

// Fills `out` (CV_32SC1, target size; reallocated when needed) with the
// source labels transferred to the target as above and returns how many
// target pixels got a non-zero label. With `depth_agrees`, also marks
// (CV_8UC1, 1) every target pixel whose point passes the depth conditions,
// whatever the facing, normal, colour and label: what the source saw of the
// target's surfaces (instance association weighs a pair's count against
// it). Fails naming the image when a size or type does not match its
// camera.
StatusOr<int64_t> LookUpLabels(const LookupView& source,
                               const LookupView& target,
                               const LookupOptions& options, cv::Mat* out,
                               cv::Mat* depth_agrees = nullptr);

// The geometric part alone: per target pixel whose 3D point the source
// sees (the depth conditions above with the tolerance |ds - z| <=
// max(relative * min(z, d), absolute_m), the facing test unless
// tolerance.facing is false; no colour test), the source pixel m's
// label (possibly 0) and colour, for callers that test colour their own way
// (test-time background subtraction corrects the lighting first).
// `seen` (CV_8UC1, 1 = seen), `labels` (CV_32SC1) and `color` (CV_8UC3,
// the source's BGR at m) get the target's size; unseen pixels are 0. The
// source must have colour and labels. Returns the seen pixels.
// LookUpLabels' test is {max_relative_depth_diff, 0}; test-time
// localisation's is the paper's {0, 0.1 m}. `facing` keeps the facing test
// (LookUpLabels always has it): off where only the geometry matters, not
// whose label a surface carries (localisation matches keypoints on the
// areas; either face of a wall is the same geometry there).
struct DepthTolerance {
  double relative = 0.03;   // >= 0
  double absolute_m = 0.0;  // >= 0; one of the two > 0
  bool facing = true;
};
// `free` (CV_8UC1, target size): 1 where the source saw through the
// target's point: the point is not seen and the four source pixels around
// its projection all have valid depth farther than the point by more than
// the tolerance. The point was empty space when the source was taken (for
// a keyframe: known-free space at training time, evidence of a new or
// moved object).
struct SourcePixels {
  cv::Mat seen, labels, color, free;
};
StatusOr<int64_t> LookUpSourcePixels(const LookupView& source,
                                     const LookupView& target,
                                     const DepthTolerance& tolerance,
                                     SourcePixels* out);

// The forward splat, kept for the ablation (`transfer: splat`) and as the
// benchmark's baseline: the source's depth, colour and labels forward-warped
// into the target (WarpView, default WarpOptions), then, per target pixel
// with valid depth d, the warped label where the warped depth dw is valid
// and |dw - d| <= max_relative_depth_diff * d and, with both colours given,
// the mean absolute BGR difference of target and warped colour <=
// max_color_diff; else 0. `warped` is the warp's scratch (reused between
// calls). Same out and return value as LookUpLabels.
StatusOr<int64_t> SplatLabels(const LookupView& source,
                              const LookupView& target,
                              const LookupOptions& options, WarpResult* warped,
                              cv::Mat* out);

// The vote of several transfers into one target: per pixel, the label
// given by most of `votes` (CV_32SC1 maps of one size, 0 = no vote); a tie
// between two labels, or a winner with fewer than `min_votes` votes, leaves
// 0 (precision before recall). Every vote map must be of `size`; `out`
// becomes CV_32SC1 of `size` (all 0 without votes). Returns the labelled
// pixels.
int64_t MajorityVote(const std::vector<cv::Mat>& votes, int min_votes,
                     cv::Size size, cv::Mat* out);
// The same with a weight per vote map (weights.size() == votes.size(), each
// >= 1; empty: all 1): a label's votes are the sum of the weights of the
// maps giving it, the rest as above (test-time recognition gives an object
// match's mask more weight than one keyframe's warp).
int64_t MajorityVote(const std::vector<cv::Mat>& votes,
                     const std::vector<int>& weights, int min_votes,
                     cv::Size size, cv::Mat* out);

}  // namespace rir
