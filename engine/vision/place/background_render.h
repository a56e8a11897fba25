#pragma once
// Rendering the background model into a camera view: the expected depth,
// colour and instance label of the unmovable structure, for background
// subtraction at test time (paper §5.1).
//
// BackgroundRenderer projects the occupied leaves (centres precomputed in a
// flat array, grouped in blocks of 16^3 voxels for frustum culling) with a
// z-buffer; each leaf is splatted as a square of its projected size (edge
// `splat_scale` * f * resolution / z pixels, at least one pixel) so that
// the leaves of a surface tile the image without holes. The depth of a
// pixel is where its ray meets the plane of a leaf (its mean surface point
// and normal, BackgroundLeaf): the nearest leaf whose plane the ray meets
// inside the leaf's own voxel wins (the ray passes through that patch of
// surface); the part of a splat where the ray meets the plane outside the
// voxel (past a silhouette) only fills pixels that no in-voxel hit reaches,
// kept within one edge of the point. A leaf without a normal is drawn at
// its point's depth. A pixel shows the face of its leaf that the camera is
// on (BackgroundLeaf: the two faces of a wall between rooms).
// RenderBackgroundByRayCast casts one octomap ray per pixel instead (exact
// voxel traversal, the reference; background_bench.cc measures both:
// projection is the one to use).

#include "engine/vision/place/background_model.h"

namespace rir {

struct BackgroundRender {
  cv::Mat depth;     // CV_32FC1 metres along the optical axis, 0 = nothing
  cv::Mat color;     // CV_8UC3 BGR, black where nothing
  cv::Mat instance;  // CV_32SC1 instance id, 0 = nothing or unlabelled
};

struct BackgroundRenderOptions {
  double near_m = 0.05;  // leaves closer to the camera are not drawn
  double far_m = 20.0;   // nor further ones
  // Splat edge in units of the projected voxel edge: above 1 because a
  // surface's voxels are up to sqrt(2) apart off-axis (1.2: few holes,
  // silhouettes grow by a tenth of a voxel).
  double splat_scale = 1.2;
  // A pixel takes the nearest leaf whose plane its ray meets inside the
  // leaf's voxel (grown by `clip_margin` edges on every side); the rest of
  // a splat (the plane extended past its voxel) only fills pixels no
  // in-voxel hit reaches. Off: the nearest splat wins everywhere.
  bool clip_to_voxel = true;
  double clip_margin = 0.0;
  // With clip_to_voxel: whether the rest of a splat fills pixels no
  // in-voxel hit reaches (off: those stay empty; for measuring).
  bool fill_outside_voxel = true;
  // Each pixel shows the face of its leaf the camera is on; off: every
  // pixel shows the front face (the majority's; for measuring).
  bool two_faces = true;
};

class BackgroundRenderer {
 public:
  // Keeps a reference to `model` (must outlive the renderer) and copies
  // what projection needs (50 bytes per leaf).
  explicit BackgroundRenderer(const BackgroundModel& model,
                              BackgroundRenderOptions options = {});
  ~BackgroundRenderer();
  BackgroundRenderer(BackgroundRenderer&&) noexcept;

  // Renders the view of `camera` (intrinsics and size) at world_from_camera
  // into `out` (images allocated at the camera's size, reused when they
  // already are). Single-threaded; const, so several threads may render
  // into their own outputs.
  void Render(const Camera& camera, const Rigid3d& world_from_camera,
              BackgroundRender* out) const;

  int64_t blocks() const;
  // The model rendered (for its free-space queries).
  const BackgroundModel& model() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One octomap castRay per pixel up to `max_range_m`; the depth is that of
// the hit voxel's centre (up to half a diagonal off the surface). Slow (see
// background_bench.cc): the reference.
void RenderBackgroundByRayCast(const BackgroundModel& model,
                               const Camera& camera,
                               const Rigid3d& world_from_camera,
                               double max_range_m, BackgroundRender* out);

}  // namespace rir
