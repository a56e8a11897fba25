#pragma once
// Benchmark baseline only (included by geometry_bench.cc, not part of the
// library): the warp as it was at 2394665 (session 2), copied verbatim
// except for the name, so that geometry_bench can time the current
// WarpView against it in the same run on the same machine. Do not change
// it; delete it when the comparison is no longer wanted.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/core/hal/intrin.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/vision/camera_model.h"
#include "engine/vision/geometry/warp.h"

namespace rir {
namespace warp_baseline {
namespace {

// A z-buffer entry packs the target depth (a positive float, whose bit
// pattern orders like the value) above the source pixel index, so that the
// nearest splat wins with one integer comparison and ties are deterministic.
using ZKey = uint64_t;
constexpr ZKey kEmpty = std::numeric_limits<ZKey>::max();

inline ZKey MakeKey(float z, uint32_t index) {
  uint32_t bits;
  std::memcpy(&bits, &z, sizeof(bits));
  return (static_cast<ZKey>(bits) << 32) | index;
}
inline float KeyDepth(ZKey key) {
  const uint32_t bits = static_cast<uint32_t>(key >> 32);
  float z;
  std::memcpy(&z, &bits, sizeof(z));
  return z;
}
inline int32_t KeyIndex(ZKey key) {
  return static_cast<int32_t>(key & 0xffffffffu);
}

// Footprints overlap by this much so that neighbouring splats that should
// tile exactly do not leave rounding gaps between them.
constexpr float kSplatMargin_px = 0.05f;

Status CheckCamera(const Camera& camera, const char* role) {
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) ||
      !(camera.fy > 0)) {
    std::ostringstream m;
    m << role << " camera '" << camera.name << "' is invalid: " << camera.width
      << "x" << camera.height << ", fx = " << camera.fx
      << ", fy = " << camera.fy << " (need positive size and focal lengths)";
    return InvalidArgumentError(m.str());
  }
  return Status::Ok();
}

Status CheckOptional(const cv::Mat& image, int type, const char* type_name,
                     const cv::Size& size, const char* what) {
  if (image.empty()) return Status::Ok();
  if (image.type() != type || image.size() != size) {
    std::ostringstream m;
    m << what << " is " << image.cols << "x" << image.rows << " of OpenCV type "
      << image.type() << ", expected " << size.width << "x" << size.height
      << " " << type_name << " (like the source depth) or empty";
    return InvalidArgumentError(m.str());
  }
  return Status::Ok();
}

// Per-thread buffers kept between calls, so that a warp allocates nothing
// once the sizes are known. The z-buffer has two guard columns and two guard
// rows (stride width + 2): the 2x2 splat below may address them, always
// with kEmpty, so they stay empty. Invariant between calls: every cell of
// `zbuf` is kEmpty (the resolve pass empties each row once it is done with
// it, which is cheaper than clearing 8 bytes a pixel in a separate pass).
struct Scratch {
  std::vector<ZKey> zbuf;
  int width = 0, height = 0, stride = 0;
  // One source row, projected: target depth (0 = no splat) and the
  // footprint's inclusive pixel bounds.
  std::vector<float> z_t;
  std::vector<int32_t> u0, u1, v0, v1;
  // Source ray parts per column, x / y / z, padded to whole SIMD vectors.
  std::vector<float> col_x, col_y, col_z, depth_tail;
  // Hole filling: three rows of target depth as floats (+inf = empty) and
  // one row of "may need a pair" flags, padded to whole vectors.
  std::vector<float> depth_rows;
  std::vector<uint32_t> need_pair;

  ZKey* Row(int v) { return zbuf.data() + static_cast<size_t>(v) * stride; }
  void Prepare(int w, int h) {
    if (w == width && h == height) return;
    width = w;
    height = h;
    stride = w + 2;
    zbuf.assign(static_cast<size_t>(stride) * (h + 2), kEmpty);
  }
};

constexpr int kLanes = cv::v_float32x4::nlanes;

// Step 1a, vectorised: projects one source row (padded to whole vectors)
// into the target. Same float operations in the same order as the scalar
// definition in the header comment, so results do not depend on the lanes.
struct Projector {
  cv::v_float32x4 row_x, row_y, row_z, t_x, t_y, t_z, fx, fy, cx, cy;
  cv::v_float32x4 ratio_u, ratio_v, max_f, min_z, half, margin, lo, u_hi, v_hi,
      offset, round, inf, zero, one_f;
  cv::v_int32x4 int_offset, one, w_max, h_max, izero;

  void Row(const float* depth, const float* col_x, const float* col_y,
           const float* col_z, int n, float* z_out, int32_t* u0_out,
           int32_t* u1_out, int32_t* v0_out, int32_t* v1_out) const {
    using cv::v_float32x4;
    using cv::v_int32x4;
    for (int u = 0; u < n; u += kLanes) {
      const v_float32x4 z_s = cv::v_load(depth + u);
      // Also rejects NaN and +inf.
      v_float32x4 ok = (z_s > zero) & (z_s < inf);
      const v_float32x4 px = z_s * (cv::v_load(col_x + u) + row_x) + t_x;
      const v_float32x4 py = z_s * (cv::v_load(col_y + u) + row_y) + t_y;
      const v_float32x4 pz = z_s * (cv::v_load(col_z + u) + row_z) + t_z;
      ok = ok & (pz >= min_z);
      const v_float32x4 inv_z = one_f / pz;
      const v_float32x4 ut = fx * px * inv_z + cx;
      const v_float32x4 vt = fy * py * inv_z + cy;
      const v_float32x4 hu =
          half * cv::v_min(max_f, ratio_u * z_s * inv_z) + margin;
      const v_float32x4 hv =
          half * cv::v_min(max_f, ratio_v * z_s * inv_z) + margin;
      ok = ok & (ut + hu >= lo) & (ut - hu < u_hi) & (vt + hv >= lo) &
           (vt - hv < v_hi);
      // Pixel centres c with |c - ut| <= hu; the nearest if none. ceil(a)
      // = floor(a) + 1 unless a is an integer; the margin makes the
      // difference immaterial. floor = truncation after a positive offset.
      const cv::v_int32x4 invalid = cv::v_reinterpret_as_s32(ok) == izero;
      auto bounds = [&](const v_float32x4& c, const v_float32x4& h,
                        const v_int32x4& max_index, int32_t* lo_out,
                        int32_t* hi_out) {
        v_int32x4 a = cv::v_trunc(c - h + offset) - int_offset + one;
        v_int32x4 b = cv::v_trunc(c + h + offset) - int_offset;
        const v_int32x4 nearest = cv::v_trunc(c + round + offset) - int_offset;
        const v_int32x4 none = a > b;
        a = cv::v_max(cv::v_select(none, nearest, a), izero);
        b = cv::v_min(cv::v_select(none, nearest, b), max_index);
        // Invalid lanes get an empty footprint at the origin.
        cv::v_store(lo_out + u, cv::v_select(invalid, one, a));
        cv::v_store(hi_out + u, cv::v_select(invalid, izero, b));
      };
      bounds(ut, hu, w_max, u0_out, u1_out);
      bounds(vt, hv, h_max, v0_out, v1_out);
      cv::v_store(z_out + u, cv::v_select(ok, pz, zero));
    }
  }
};

// Step 1b + 2: writes one projected source row into the z-buffer. Most
// footprints are at most 2x2 pixels: those take four branch-free min
// updates (cells outside the footprint get kEmpty, a no-op), which beats
// data-dependent branches on the footprint's shape.
inline void SplatRow(const Scratch& s, uint32_t row_index, int n, ZKey* zbuf,
                     int stride) {
  for (int u = 0; u < n; ++u) {
    const float z = s.z_t[u];
    if (z == 0.0f) continue;
    const ZKey key = MakeKey(z, row_index + u);
    const int x0 = s.u0[u], x1 = s.u1[u], y0 = s.v0[u], y1 = s.v1[u];
    ZKey* c = zbuf + static_cast<size_t>(y0) * stride + x0;
    if (x1 - x0 <= 1 && y1 - y0 <= 1) {
      const bool any = x1 >= x0 && y1 >= y0;
      const bool wide = x1 > x0, tall = y1 > y0;
      c[0] = std::min(c[0], any ? key : kEmpty);
      c[1] = std::min(c[1], any && wide ? key : kEmpty);
      c[stride] = std::min(c[stride], any && tall ? key : kEmpty);
      c[stride + 1] = std::min(c[stride + 1], wide && tall ? key : kEmpty);
      continue;
    }
    for (int y = y0; y <= y1; ++y, c += stride) {
      for (int x = 0; x <= x1 - x0; ++x) c[x] = std::min(c[x], key);
    }
  }
}

// Steps 1 + 2 for the whole source image.
void Splat(const Camera& src, const cv::Mat& depth_m, const Camera& dst,
           const Rigid3d& target_from_source, const WarpOptions& options,
           Scratch* s) {
  const Eigen::Matrix3f r =
      target_from_source.rotation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = target_from_source.translation.cast<float>();
  // target point = z_s * (R * ray(u, v)) + t, with R * ray split into a
  // column part and a row part so the inner loop is a few multiply-adds.
  const int n = (src.width + kLanes - 1) / kLanes * kLanes;
  s->col_x.assign(n, 0.0f);
  s->col_y.assign(n, 0.0f);
  s->col_z.assign(n, 0.0f);
  for (int u = 0; u < src.width; ++u) {
    const Eigen::Vector3f c =
        r.col(0) * static_cast<float>((u - src.cx) / src.fx);
    s->col_x[u] = c.x();
    s->col_y[u] = c.y();
    s->col_z[u] = c.z();
  }
  for (auto* v : {&s->u0, &s->u1, &s->v0, &s->v1}) v->resize(n);
  s->z_t.resize(n);
  s->depth_tail.assign(n, 0.0f);  // rows padded with invalid depth

  Projector p;
  p.t_x = cv::v_setall_f32(t.x());
  p.t_y = cv::v_setall_f32(t.y());
  p.t_z = cv::v_setall_f32(t.z());
  p.fx = cv::v_setall_f32(static_cast<float>(dst.fx));
  p.fy = cv::v_setall_f32(static_cast<float>(dst.fy));
  p.cx = cv::v_setall_f32(static_cast<float>(dst.cx));
  p.cy = cv::v_setall_f32(static_cast<float>(dst.cy));
  p.ratio_u = cv::v_setall_f32(static_cast<float>(dst.fx / src.fx));
  p.ratio_v = cv::v_setall_f32(static_cast<float>(dst.fy / src.fy));
  p.max_f = cv::v_setall_f32(static_cast<float>(options.max_splat_px));
  p.min_z = cv::v_setall_f32(static_cast<float>(options.min_depth_m));
  p.half = cv::v_setall_f32(0.5f);
  p.margin = cv::v_setall_f32(kSplatMargin_px);
  p.lo = cv::v_setall_f32(-0.5f);
  p.u_hi = cv::v_setall_f32(dst.width - 0.5f);
  p.v_hi = cv::v_setall_f32(dst.height - 0.5f);
  p.round = cv::v_setall_f32(0.5f);
  p.inf = cv::v_setall_f32(std::numeric_limits<float>::infinity());
  p.zero = cv::v_setzero_f32();
  p.one_f = cv::v_setall_f32(1.0f);
  // Every coordinate reaching the truncation is > -1 - max_splat_px; a
  // small power of two keeps the float rounding of x + offset below 1e-3
  // px for images up to 8k.
  int int_offset = 16;
  while (int_offset < options.max_splat_px + 2) int_offset *= 2;
  p.offset = cv::v_setall_f32(static_cast<float>(int_offset));
  p.int_offset = cv::v_setall_s32(int_offset);
  p.one = cv::v_setall_s32(1);
  p.izero = cv::v_setzero_s32();
  p.w_max = cv::v_setall_s32(dst.width - 1);
  p.h_max = cv::v_setall_s32(dst.height - 1);

  const bool padded = n != src.width;
  for (int v = 0; v < src.height; ++v) {
    const Eigen::Vector3f row_part =
        r.col(1) * static_cast<float>((v - src.cy) / src.fy) + r.col(2);
    p.row_x = cv::v_setall_f32(row_part.x());
    p.row_y = cv::v_setall_f32(row_part.y());
    p.row_z = cv::v_setall_f32(row_part.z());
    const float* depth = depth_m.ptr<float>(v);
    if (padded) {  // v_load must not read past the row
      std::copy(depth, depth + src.width, s->depth_tail.begin());
      depth = s->depth_tail.data();
    }
    p.Row(depth, s->col_x.data(), s->col_y.data(), s->col_z.data(), n,
          s->z_t.data(), s->u0.data(), s->u1.data(), s->v0.data(),
          s->v1.data());
    SplatRow(*s, static_cast<uint32_t>(v) * src.width, src.width,
             s->zbuf.data(), s->stride);
  }
}

// Step 3 for one interior pixel: the nearest agreeing opposite pair.
inline ZKey BestPair(const ZKey* c, int w, float jump) {
  const ZKey pairs[4][2] = {{c[-1], c[1]},
                            {c[-w], c[w]},
                            {c[-w - 1], c[w + 1]},
                            {c[-w + 1], c[w - 1]}};
  float best_depth = std::numeric_limits<float>::infinity();
  ZKey best = kEmpty;
  for (const auto& pair : pairs) {
    if (pair[0] == kEmpty || pair[1] == kEmpty) continue;
    const float a = KeyDepth(pair[0]), b = KeyDepth(pair[1]);
    const float lo = std::min(a, b);
    if (std::abs(a - b) > jump * lo) continue;
    const float mean = 0.5f * (a + b);
    if (mean < best_depth) {
      best_depth = mean;
      best = MakeKey(
          mean, static_cast<uint32_t>(KeyIndex(a <= b ? pair[0] : pair[1])));
    }
  }
  return best;
}

}  // namespace

inline Status WarpViewBaseline(const Camera& source_camera,
                               const Rigid3d& world_from_source,
                               const cv::Mat& source_depth_m,
                               const cv::Mat& source_color,
                               const cv::Mat& source_labels,
                               const Camera& target_camera,
                               const Rigid3d& world_from_target,
                               const WarpOptions& options, WarpResult* result) {
  RIR_RETURN_IF_ERROR(options.Check());
  RIR_RETURN_IF_ERROR(CheckCamera(source_camera, "source"));
  RIR_RETURN_IF_ERROR(CheckCamera(target_camera, "target"));
  RIR_RETURN_IF_ERROR(
      CheckDepthImage(source_camera, source_depth_m, "source depth"));
  const cv::Size src_size = source_depth_m.size();
  RIR_RETURN_IF_ERROR(CheckOptional(source_color, CV_8UC3, "CV_8UC3", src_size,
                                    "source colour"));
  RIR_RETURN_IF_ERROR(CheckOptional(source_labels, CV_32SC1, "CV_32SC1",
                                    src_size, "source labels"));

  const int w = target_camera.width, h = target_camera.height;
  thread_local Scratch scratch;
  scratch.Prepare(w, h);
  const Rigid3d target_from_source =
      world_from_target.Inverse() * world_from_source;
  Splat(source_camera, source_depth_m, target_camera, target_from_source,
        options, &scratch);
  const int stride = scratch.stride;

  result->depth_m.create(h, w, CV_32FC1);
  result->valid.create(h, w, CV_8UC1);
  result->source_index.create(h, w, CV_32SC1);
  const bool has_color = !source_color.empty();
  const bool has_labels = !source_labels.empty();
  if (has_color)
    result->color.create(h, w, CV_8UC3);
  else
    result->color.release();
  if (has_labels)
    result->labels.create(h, w, CV_32SC1);
  else
    result->labels.release();

  const float jump = static_cast<float>(options.max_relative_depth_jump);
  const float inv_one_plus_jump = 1.0f / (1.0f + jump);
  const bool fill = options.fill_holes && w >= 3 && h >= 3;
  // Flat source arrays: source_index is row * width + col of them.
  const cv::Mat color_flat = has_color && !source_color.isContinuous()
                                 ? source_color.clone()
                                 : source_color;
  const cv::Mat labels_flat = has_labels && !source_labels.isContinuous()
                                  ? source_labels.clone()
                                  : source_labels;
  const cv::Vec3b* color_in = has_color ? color_flat.ptr<cv::Vec3b>() : nullptr;
  const int32_t* labels_in = has_labels ? labels_flat.ptr<int32_t>() : nullptr;
  // Row minima over three columns of the rows above and below, so that the
  // nearest of the 8 neighbours costs 4 loads instead of 8.
  // Which pixels can a pair change? Only those with a neighbour nearer than
  // depth / (1 + jump) (or any neighbour, for an empty pixel): found for
  // four pixels at a time on float depth rows, so that most pixels skip
  // BestPair. Exact, since positive floats order like their bits.
  const int padded_w = (w + 2 + kLanes - 1) / kLanes * kLanes + kLanes;
  if (fill) {
    scratch.depth_rows.resize(3 * static_cast<size_t>(padded_w));
    scratch.need_pair.resize(padded_w);
  }
  auto depth_row = [&](int row) {
    return scratch.depth_rows.data() + static_cast<size_t>(row % 3) * padded_w;
  };
  const cv::v_uint32x4 empty_bits = cv::v_setall_u32(0xffffffffu);
  const cv::v_uint32x4 inf_bits = cv::v_setall_u32(0x7f800000u);
  auto extract_depth = [&](int row) {
    // The high halves of the keys (little-endian: the odd 32-bit words);
    // reads up to a vector past the row, into the guard cells or the next
    // row, which only fills padding.
    const uint32_t* words = reinterpret_cast<const uint32_t*>(scratch.Row(row));
    float* out = depth_row(row);
    for (int u = 0; u < w; u += kLanes) {
      cv::v_uint32x4 lo, hi;
      cv::v_load_deinterleave(words + 2 * u, lo, hi);
      hi = cv::v_select(hi == empty_bits, inf_bits, hi);
      cv::v_store(out + u, cv::v_reinterpret_as_f32(hi));
    }
  };
  const cv::v_float32x4 pair_factor = cv::v_setall_f32(inv_one_plus_jump);
  auto find_candidates = [&](int row) {
    const float* up = depth_row(row - 1);
    const float* mid = depth_row(row);
    const float* down = depth_row(row + 1);
    uint32_t* need = scratch.need_pair.data();
    for (int u = 1; u < w - 1; u += kLanes) {
      using cv::v_load;
      using cv::v_min;
      const cv::v_float32x4 nearest =
          v_min(v_min(v_min(v_load(up + u - 1), v_load(up + u)),
                      v_min(v_load(up + u + 1), v_load(mid + u - 1))),
                v_min(v_min(v_load(mid + u + 1), v_load(down + u - 1)),
                      v_min(v_load(down + u), v_load(down + u + 1))));
      cv::v_store(need + u, cv::v_reinterpret_as_u32(
                                nearest < v_load(mid + u) * pair_factor));
    }
  };
  if (fill) {
    extract_depth(0);
    extract_depth(1);
  }
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
                "extract_depth reads the high half of a key as word 1");
  int num_valid = 0;
  for (int v = 0; v < h; ++v) {
    const ZKey* line = scratch.Row(v);
    float* d_out = result->depth_m.ptr<float>(v);
    uint8_t* valid_out = result->valid.ptr<uint8_t>(v);
    int32_t* index_out = result->source_index.ptr<int32_t>(v);
    cv::Vec3b* color_out =
        has_color ? result->color.ptr<cv::Vec3b>(v) : nullptr;
    int32_t* label_out = has_labels ? result->labels.ptr<int32_t>(v) : nullptr;
    const bool interior_row = fill && v > 0 && v < h - 1;
    if (interior_row) {
      extract_depth(v + 1);
      find_candidates(v);
    }
    const uint32_t* need = scratch.need_pair.data();
    for (int u = 0; u < w; ++u) {
      ZKey key = line[u];
      if (interior_row && u > 0 && u < w - 1) {
        if (need[u] != 0) {
          const ZKey pair = BestPair(line + u, stride, jump);
          if (pair != kEmpty &&
              (key == kEmpty ||
               KeyDepth(key) > KeyDepth(pair) * (1.0f + jump))) {
            key = pair;
          }
        }
      }
      if (key == kEmpty) {
        d_out[u] = 0.0f;
        valid_out[u] = 0;
        index_out[u] = -1;
        if (has_color) color_out[u] = cv::Vec3b(0, 0, 0);
        if (has_labels) label_out[u] = 0;
        continue;
      }
      const int32_t index = KeyIndex(key);
      d_out[u] = KeyDepth(key);
      valid_out[u] = 255;
      index_out[u] = index;
      ++num_valid;
      if (has_color) color_out[u] = color_in[index];
      if (has_labels) label_out[u] = labels_in[index];
    }
    // Row v - 1 was last read (as a neighbour) by this row: empty it for
    // the next call (Scratch's invariant).
    if (v > 0) std::fill_n(scratch.Row(v - 1), w, kEmpty);
  }
  std::fill_n(scratch.Row(h - 1), w, kEmpty);
  result->num_valid = num_valid;
  return Status::Ok();
}

}  // namespace warp_baseline
}  // namespace rir
