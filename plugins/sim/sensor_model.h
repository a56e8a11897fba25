#pragma once
// Sensor model of a Kinect v1 / Asus Xtion (structured light, 640×480),
// applied to the renderer's ideal images. Every effect can be switched off;
// Ideal() switches all of them off (exact geometry for tests).
//
// Depth (numbers and sources in plugins/sim/README.md):
//  - disparity d = b·f/z with baseline b = 7.5 cm; Gaussian disparity noise
//    (σ_d px) gives axial noise σ_z = z²·σ_d/(b·f), growing with z²
//    (Khoshelham & Elberink 2012: σ_z ≈ 1.5 mm at 0.5 m, ~4 cm at 5 m);
//  - disparity quantised to 1/8 px (the Kinect's sub-pixel step);
//  - valid range [camera.depth_min_m, camera.depth_max_m];
//  - missing depth in the projector's shadow next to depth discontinuities
//    and on a band along edges; at grazing incidence; on dark, glossy or
//    transparent materials (the renderer's dropout map); in the rightmost
//    columns, where the Kinect's correlation window does not fit.
// Colour: optical blur, auto-exposure gain per frame (adapts to the image's
// brightness, with a small flicker), signal-dependent sensor noise.
// Randomness is a hash of (seed, pixel): same seed -> identical images,
// independent of threads. ApplySensor is thread-safe (per-thread scratch).

#include <cstdint>
#include <opencv2/core.hpp>

#include "engine/vision/types.h"
#include "plugins/sim/rasterizer.h"

namespace rir::sim {

struct SensorOptions {
  bool depth_noise = true;         // Gaussian disparity noise
  bool depth_quantization = true;  // 1/8 px disparity steps
  bool depth_range = true;         // drop depth outside the valid range
  bool depth_edges = true;         // projector shadow + edge band dropout
  bool depth_grazing = true;       // drop depth at grazing incidence
  bool depth_materials = true;     // dark / glossy / transparent dropout
  bool depth_border = true;        // the invalid right-hand columns
  bool color_blur = true;
  bool color_noise = true;
  bool auto_exposure = true;

  double baseline_m = 0.075;         // IR projector to IR camera
  double disparity_sigma_px = 0.045;  // tuned against 7-Scenes/SUN3D planes
  double disparity_step_px = 0.125;
  double edge_jump_ratio = 0.04;  // relative depth jump that makes an edge
  int edge_band_px = 3;             // pixels within this of an edge (>= 1)
  double edge_dropout = 0.7;        // probability a pixel on an edge is lost
  int border_right_px = 8;        // invalid columns at the right (>= 0)
  double grazing_cos = 0.17;      // below this |cos| (80°) depth is lost
  double color_blur_sigma_px = 0.7;
  double color_read_noise = 1.5;   // 8-bit levels
  double color_shot_noise = 0.03;  // variance per level of signal
  double exposure_target = 0.45;   // mean brightness AE aims at (0..1)
  double exposure_flicker = 0.03;  // relative random gain per frame

  static SensorOptions Ideal();
};

// Turns the ideal render of one camera into sensor images: BGR8 colour and
// float depth in metres (0 = invalid). `noise_seed` should differ per frame
// and camera.
void ApplySensor(const SensorOptions& options, const Camera& camera,
                 uint64_t noise_seed, const RenderOutput& ideal, cv::Mat* color,
                 cv::Mat* depth);

}  // namespace rir::sim
