#include "plugins/sim/sensor_model.h"

#include <algorithm>
#include <array>
#include <boost/math/special_functions/erf.hpp>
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
inline uint64_t Hash(uint64_t seed, uint64_t i) {
  return Mix(seed ^ (i * 0xD6E8FEB86659FD93ull));
}
inline float Unit24(uint64_t h) { return (h >> 40) * (1.0f / 16777216.0f); }

// Standard normal quantiles at the centres of 2^16 equal-probability cells:
// 16 bits of a hash give one normal sample (tails cut at 4.4 sigma), so one
// 64-bit hash serves up to four samples.
const std::array<float, 65536>& NormalTable() {
  static const auto* table = [] {
    auto* t = new std::array<float, 65536>;
    for (size_t i = 0; i < t->size(); ++i) {
      const double p = (i + 0.5) / t->size();
      (*t)[i] =
          static_cast<float>(std::sqrt(2.0) * boost::math::erf_inv(2 * p - 1));
    }
    return t;
  }();
  return *table;
}

void Depth(const SensorOptions& o, const Camera& cam, uint64_t seed,
           const RenderOutput& ideal, cv::Mat* out) {
  const cv::Mat& zin = ideal.depth;
  const int w = zin.cols, h = zin.rows;
  out->create(h, w, CV_32FC1);
  const auto& normal = NormalTable();
  const float bf = static_cast<float>(o.baseline_m * cam.fx);
  const float step = static_cast<float>(o.disparity_step_px);
  const float sigma = static_cast<float>(o.disparity_sigma_px);
  const float jump = static_cast<float>(o.edge_jump_ratio);
  const float edge_p = static_cast<float>(o.edge_dropout);
  const float grazing = static_cast<float>(o.grazing_cos);
  const float zmin = static_cast<float>(cam.depth_min_m),
              zmax = static_cast<float>(cam.depth_max_m);
  const int valid_w =
      o.depth_border ? std::max(0, w - std::max(0, o.border_right_px)) : w;
  // Edge pixels (a 4-neighbour is empty or jumps by more than `jump`),
  // widened to the band the block matcher loses.
  thread_local cv::Mat edges;
  if (o.depth_edges) {
    edges.create(h, w, CV_8UC1);
    for (int y = 0; y < h; ++y) {
      const float* up = zin.ptr<float>(std::max(0, y - 1));
      const float* row = zin.ptr<float>(y);
      const float* down = zin.ptr<float>(std::min(h - 1, y + 1));
      uint8_t* e = edges.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        const float z = row[x], lim = jump * z;
        auto differs = [&](float zn) {
          return zn <= 0 || std::abs(zn - z) > lim;
        };
        e[x] = z > 0 &&
               ((x > 0 && differs(row[x - 1])) ||
                (x + 1 < w && differs(row[x + 1])) ||
                (y > 0 && differs(up[x])) || (y + 1 < h && differs(down[x])));
      }
    }
    if (o.edge_band_px > 1) {
      const int k = 2 * o.edge_band_px - 1;
      cv::dilate(edges, edges,
                 cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    }
  }
  for (int y = 0; y < h; ++y) {
    const float* z_row = zin.ptr<float>(y);
    const float* inc = ideal.incidence.ptr<float>(y);
    const float* drop = ideal.dropout.ptr<float>(y);
    const uint8_t* edge = o.depth_edges ? edges.ptr<uint8_t>(y) : nullptr;
    float* d_out = out->ptr<float>(y);
    // Projector shadow: the projector sits `baseline` to the camera's left
    // (-x), so a surface point is hidden from it when a nearer surface to
    // its left casts over it. In projector coordinates u_p = u - bf/z;
    // scanning left to right, a point is lit only if its u_p exceeds every
    // u_p seen so far.
    float max_up = -1e9f;
    for (int x = 0; x < w; ++x) {
      const float z = z_row[x];
      d_out[x] = 0.0f;
      if (z <= 0) continue;
      const float up = x - bf / z;
      const bool shadow = up < max_up - 0.5f;
      max_up = std::max(max_up, up);
      if (x >= valid_w) continue;
      // Streams of one pixel hash: 24 bits edge, 24 bits material, 16 noise.
      const uint64_t r = Hash(seed, static_cast<uint64_t>(y) * w + x);
      if (o.depth_edges && (shadow || (edge[x] && Unit24(r) < edge_p)))
        continue;
      if (o.depth_grazing && inc[x] < grazing) continue;
      if (o.depth_materials && Unit24(r << 24) < drop[x]) continue;
      float zs = z;
      if (o.depth_noise || o.depth_quantization) {
        float disp = bf / z;
        if (o.depth_noise) disp += sigma * normal[r & 0xFFFF];
        if (o.depth_quantization)
          disp =
              static_cast<float>(static_cast<int>(disp / step + 0.5f)) * step;
        zs = disp > 1e-3f ? bf / disp : 0.0f;
      }
      if (o.depth_range && (zs < zmin || zs > zmax)) continue;
      d_out[x] = zs;
    }
  }
}

void Color(const SensorOptions& o, uint64_t seed, const RenderOutput& ideal,
           cv::Mat* out) {
  thread_local cv::Mat blurred;
  const cv::Mat* img = &ideal.color;
  if (o.color_blur) {
    cv::GaussianBlur(ideal.color, blurred, cv::Size(3, 3),
                     o.color_blur_sigma_px);
    img = &blurred;
  }
  float gain = 1.0f;
  if (o.auto_exposure) {
    // Mean brightness on a sparse grid is what the firmware meters.
    double sum = 0;
    int n = 0;
    for (int y = 4; y < img->rows; y += 8) {
      const auto* row = img->ptr<cv::Vec3b>(y);
      for (int x = 4; x < img->cols; x += 8, ++n)
        sum += (row[x][0] + row[x][1] + row[x][2]) / 3.0;
    }
    const double mean = std::max(1.0, sum / std::max(1, n)) / 255.0;
    // Partial adaptation (exponent < 1) and limits, like a real AE loop.
    gain = static_cast<float>(
        std::clamp(std::pow(o.exposure_target / mean, 0.6), 0.6, 1.8));
    gain *= 1.0f + static_cast<float>(o.exposure_flicker) *
                       NormalTable()[Hash(seed, ~0ull) & 0xFFFF];
  }
  // Per input level: the exposed signal and its noise sigma.
  float level[256], sd[256];
  const float read2 =
      static_cast<float>(o.color_read_noise * o.color_read_noise);
  const float shot = static_cast<float>(o.color_shot_noise);
  for (int v = 0; v < 256; ++v) {
    level[v] = v * gain;
    sd[v] = o.color_noise ? std::sqrt(read2 + shot * level[v]) : 0.0f;
  }
  const auto& normal = NormalTable();
  out->create(img->size(), CV_8UC3);
  const int w = img->cols;
  for (int y = 0; y < img->rows; ++y) {
    const uint8_t* src = img->ptr<uint8_t>(y);
    uint8_t* dst = out->ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      // One hash, three 16-bit normal samples (B, G, R).
      const uint64_t r =
          o.color_noise ? Hash(seed, static_cast<uint64_t>(y) * w + x) : 0;
      for (int c = 0; c < 3; ++c) {
        const uint8_t s = src[3 * x + c];
        dst[3 * x + c] = cv::saturate_cast<uint8_t>(
            level[s] + sd[s] * normal[(r >> (16 * c)) & 0xFFFF]);
      }
    }
  }
}

}  // namespace

SensorOptions SensorOptions::Ideal() {
  SensorOptions o;
  o.depth_noise = o.depth_quantization = o.depth_range = o.depth_edges = false;
  o.depth_grazing = o.depth_materials = o.depth_border = false;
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
