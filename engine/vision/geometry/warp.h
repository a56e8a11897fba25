#pragma once
// Z-buffered forward warping of an RGB-D view (depth, and optionally colour
// and instance labels) into another camera: the work-horse of instance
// association, label propagation, localisation and background subtraction.
//
// Algorithm:
//  1. Splat. Every source pixel with valid depth is back-projected, moved
//     into the target frame (target_from_source = world_from_target^-1 *
//     world_from_source) and projected. It covers the target pixel centres
//     inside its footprint: a square of side f = (target.fx / source.fx) *
//     (z_source / z_target) target pixels centred on the projection (at
//     least the nearest pixel, at most max_splat_px wide), so a view that
//     comes closer does not break up into dots.
//  2. Z-buffer. A target pixel keeps the splat with the smallest target
//     depth; ties go to the smaller source pixel index (deterministic).
//  3. Hole filling (one pass, on the splat result). A pixel is filled from
//     two opposite neighbours (left/right, up/down or a diagonal) whose
//     depths agree within max_relative_depth_jump: it takes their mean depth
//     and the colour/label of the nearer one. The closest such agreeing pair
//     also replaces a splat that is farther than it by more than the jump
//     (a far surface seen through a one-pixel gap of a near one). Pixels are
//     never filled across a depth discontinuity or grown outwards at a
//     silhouette, since that needs agreeing neighbours on both sides.
//
// What "valid" means: valid(v, u) = 255 exactly when the target pixel got a
// depth by (1) or (3), i.e. some surface seen by the source with valid depth
// lies in front of the target camera (z_target >= min_depth_m) at that
// pixel and it is the nearest such surface. Invalid (0): outside the source
// view, invalid source depth, disoccluded (hidden in the source but visible
// in the target), or behind the target camera. Where invalid, depth is 0,
// colour is (0, 0, 0), label is 0 and source_index is -1. "Valid" says
// nothing about whether the target camera really sees that surface (it may
// have moved): comparing with the target's own depth is the caller's job.
//
// Speed: one pass over the source, one over the target, no allocation when
// a WarpResult and a WarpWorkspace are reused with the same sizes. The
// projection runs eight pixels at a time with AVX2 when the CPU has it
// (chosen at run time), else four (OpenCV universal intrinsics), with the
// same float operations as the scalar formula, so results do not depend on
// the path; footprints up to 2x2 are written without branches. Target rows
// are resolved (step 3 and the outputs) as soon as no later source row can
// reach them, by a conservative per-row bound, so the z-buffer rows are
// still in cache; colour and labels are gathered once per target pixel
// from the winning source index. The thread_local form keeps one
// workspace per calling thread, so WarpView is safe to call from several
// threads at once. Output is bitwise identical to a plain scalar
// implementation (warp_equivalence_test.cc, 300 real-frame warps) and to
// the baseline warp (checked before timing in geometry_bench); CPU time
// about 0.75x of that warp with colour and labels, 0.65x depth only
// (engine/vision/README.md).

#include <memory>
#include <opencv2/core.hpp>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct WarpOptions {
  // Largest splat footprint side, in target pixels (>= 1). Bounds the cost
  // when the target is much closer to the surface than the source.
  int max_splat_px = 4;
  // Relative depth difference (|d1 - d2| / min(d1, d2)) above which two
  // neighbours are on different surfaces; used by hole filling (> 0).
  double max_relative_depth_jump = 0.03;
  // Fill one-pixel holes and see-through gaps (step 3 above).
  bool fill_holes = true;
  // Points nearer than this to the target camera plane are dropped (> 0 m).
  double min_depth_m = 0.05;

  Status Check() const;
};

struct WarpResult {
  cv::Mat depth_m;  // CV_32FC1, target size: z in the target frame, 0 = invalid
  cv::Mat color;    // CV_8UC3 BGR, only when a source colour was given
  cv::Mat labels;   // CV_32SC1, only when source labels were given
  cv::Mat valid;    // CV_8UC1: 255 = valid, 0 = invalid (see above)
  cv::Mat source_index;  // CV_32SC1: row * width + col of the source pixel
                         // whose value was taken, -1 = invalid
  int num_valid = 0;     // number of valid pixels
};

struct WarpScratch;  // defined in warp.cc

// Buffers a warp needs besides its result (the z-buffer, 8 bytes per target
// pixel, and a few rows), kept between calls so that repeated warps allocate
// nothing. Not thread-safe: use one workspace per thread. Movable, not
// copyable.
class WarpWorkspace {
 public:
  WarpWorkspace();
  ~WarpWorkspace();
  WarpWorkspace(WarpWorkspace&&) noexcept;
  WarpWorkspace& operator=(WarpWorkspace&&) noexcept;

 private:
  friend Status WarpView(const Camera&, const Rigid3d&, const cv::Mat&,
                         const cv::Mat&, const cv::Mat&, const Camera&,
                         const Rigid3d&, const WarpOptions&, WarpWorkspace*,
                         WarpResult*);
  std::unique_ptr<WarpScratch> scratch_;
};

// Warps source depth (CV_32FC1 metres, 0 = invalid, source camera size),
// optional colour (CV_8UC3, same size, or empty) and optional labels
// (CV_32SC1, same size, or empty) into the target camera. `result` buffers
// are reused when they have the right size and type. Errors name the
// offending image and what is wrong; `result` is then unspecified.
Status WarpView(const Camera& source_camera, const Rigid3d& world_from_source,
                const cv::Mat& source_depth_m, const cv::Mat& source_color,
                const cv::Mat& source_labels, const Camera& target_camera,
                const Rigid3d& world_from_target, const WarpOptions& options,
                WarpResult* result);

// The same with caller-owned buffers; the form above uses one workspace per
// calling thread (thread_local), kept for the thread's lifetime.
Status WarpView(const Camera& source_camera, const Rigid3d& world_from_source,
                const cv::Mat& source_depth_m, const cv::Mat& source_color,
                const cv::Mat& source_labels, const Camera& target_camera,
                const Rigid3d& world_from_target, const WarpOptions& options,
                WarpWorkspace* workspace, WarpResult* result);

// For tests and benchmarks: whether WarpView may use its AVX2 code path on
// CPUs that have AVX2 (default true). The output is bitwise the same either
// way; this only lets a test check that on a machine with AVX2.
void SetWarpAvx2ForTesting(bool allow);

// Convenience form for an RgbdImage and optional LabelMap.
StatusOr<WarpResult> WarpRgbd(const Camera& source_camera,
                              const Rigid3d& world_from_source,
                              const RgbdImage& source,
                              const LabelMap* source_labels,
                              const Camera& target_camera,
                              const Rigid3d& world_from_target,
                              const WarpOptions& options = {});

}  // namespace rir
