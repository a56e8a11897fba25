#include "plugins/sim/sensor_model.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace rir::sim {
namespace {

// Counter-based random numbers: one hash per (seed, pixel, stream).
inline uint64_t Mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
inline float Uniform(uint64_t seed, uint64_t i) {
  return (Mix(seed ^ (i * 0xD6E8FEB86659FD93ull)) >> 40) * (1.0f / 16777216.0f);
}
// Approximately standard normal (sum of four uniforms, variance matched).
inline float Gauss(uint64_t seed, uint64_t i) {
  const uint64_t h = Mix(seed ^ (i * 0xA0761D6478BD642Full));
  const float s = (h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48);
  return (s * (1.0f / 65535.0f) - 2.0f) * 1.7320508f;
}

void Depth(const SensorOptions& o, const Camera& cam, uint64_t seed,
           const RenderOutput& ideal, cv::Mat* out) {
  const int w = ideal.depth.cols, h = ideal.depth.rows;
  *out = ideal.depth.clone();
  const float bf = static_cast<float>(o.baseline_m * cam.fx);
  const float step = static_cast<float>(o.disparity_step_px);
  const float sigma = static_cast<float>(o.disparity_sigma_px);
  const float jump = static_cast<float>(o.edge_jump_ratio);
  for (int y = 0; y < h; ++y) {
    const float* z_row = ideal.depth.ptr<float>(y);
    const float* inc = ideal.incidence.ptr<float>(y);
    const float* drop = ideal.dropout.ptr<float>(y);
    float* d_out = out->ptr<float>(y);
    // Projector shadow: the projector sits `baseline` to the camera's left
    // (-x), so a surface point is hidden from it when a nearer surface to
    // its left casts over it. In projector coordinates u_p = u - bf/z;
    // scanning left to right, a point is lit only if its u_p exceeds every
    // u_p seen so far.
    float max_up = -1e9f;
    for (int x = 0; x < w; ++x) {
      const float z = z_row[x];
      if (z <= 0) continue;
      const uint64_t i = static_cast<uint64_t>(y) * w + x;
      const float up = x - bf / z;
      bool lost = false;
      if (o.depth_edges) {
        if (up < max_up - 0.5f) lost = true;
        // The block matcher fails on a band along depth edges.
        for (int k = 0; k < 4 && !lost; ++k) {
          const int nx = x + (k == 0) - (k == 1), ny = y + (k == 2) - (k == 3);
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const float zn = ideal.depth.at<float>(ny, nx);
          if ((zn <= 0 || std::abs(zn - z) > jump * z) && Uniform(seed + 11, i) < o.edge_dropout) {
            lost = true;
          }
        }
      }
      max_up = std::max(max_up, up);
      if (o.depth_grazing && inc[x] < o.grazing_cos) lost = true;
      if (o.depth_materials && Uniform(seed + 17, i) < drop[x]) lost = true;
      float zs = z;
      if (!lost && (o.depth_noise || o.depth_quantization)) {
        float disp = bf / z;
        if (o.depth_noise) disp += sigma * Gauss(seed + 23, i);
        if (o.depth_quantization) disp = std::round(disp / step) * step;
        zs = disp > 1e-3f ? bf / disp : 0.0f;
      }
      if (o.depth_range && (zs < cam.depth_min_m || zs > cam.depth_max_m)) lost = true;
      d_out[x] = lost ? 0.0f : zs;
    }
  }
}

void Color(const SensorOptions& o, uint64_t seed, const RenderOutput& ideal, cv::Mat* out) {
  cv::Mat img;
  if (o.color_blur) {
    cv::GaussianBlur(ideal.color, img, cv::Size(3, 3), o.color_blur_sigma_px);
  } else {
    img = ideal.color.clone();
  }
  float gain = 1.0f;
  if (o.auto_exposure) {
    // Mean brightness on a sparse grid is what the firmware meters.
    double sum = 0;
    int n = 0;
    for (int y = 4; y < img.rows; y += 8) {
      const auto* row = img.ptr<cv::Vec3b>(y);
      for (int x = 4; x < img.cols; x += 8, ++n) sum += (row[x][0] + row[x][1] + row[x][2]) / 3.0;
    }
    const double mean = std::max(1.0, sum / std::max(1, n)) / 255.0;
    // Partial adaptation (exponent < 1) and limits, like a real AE loop.
    gain = static_cast<float>(std::clamp(std::pow(o.exposure_target / mean, 0.6), 0.6, 1.8));
    gain *= 1.0f + static_cast<float>(o.exposure_flicker) * Gauss(seed + 5, 0x7FFFFFFF);
  }
  const float read = static_cast<float>(o.color_read_noise);
  const float shot = static_cast<float>(o.color_shot_noise);
  out->create(img.size(), CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    const auto* src = img.ptr<cv::Vec3b>(y);
    auto* dst = out->ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        float v = src[x][c] * gain;
        if (o.color_noise) {
          const uint64_t i = (static_cast<uint64_t>(y) * img.cols + x) * 3 + c;
          v += std::sqrt(read * read + shot * v) * Gauss(seed + 29, i);
        }
        dst[x][c] = cv::saturate_cast<uint8_t>(v);
      }
    }
  }
}

}  // namespace

SensorOptions SensorOptions::Ideal() {
  SensorOptions o;
  o.depth_noise = o.depth_quantization = o.depth_range = o.depth_edges = false;
  o.depth_grazing = o.depth_materials = false;
  o.color_blur = o.color_noise = o.auto_exposure = false;
  return o;
}

void ApplySensor(const SensorOptions& options, const Camera& camera,
                 uint64_t noise_seed, const RenderOutput& ideal, cv::Mat* color,
                 cv::Mat* depth) {
  const uint64_t seed = Mix(noise_seed);
  Depth(options, camera, seed, ideal, depth);
  Color(options, seed ^ 0x5555, ideal, color);
}

}  // namespace rir::sim
