// Steps 1 and 2 of the warp (warp.h): projection of the source pixels into
// the target and z-buffer splatting, with an AVX2 projection chosen at run
// time.

#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core/hal/intrin.hpp>
#include <vector>

#include "engine/vision/camera_model.h"
#include "engine/vision/geometry/warp.h"
#include "engine/vision/geometry/warp_internal.h"

namespace rir {
namespace warp_internal {
namespace {

using Scratch = WarpScratch;

// SetWarpAvx2ForTesting.
std::atomic<bool> g_allow_avx2{true};

// The four cells of a footprint of at most 2x2 pixels, by shape code
// (bit 0: not empty, bit 1: two columns, bit 2: two rows): 0 for cells in
// the footprint, ~0 for the others, so that key | mask is the key or kEmpty
// (a no-op in the z-buffer minimum).
constexpr ZKey kIn = 0, kOut = kEmpty;
constexpr ZKey kCellMasks[8][4] = {
    {kOut, kOut, kOut, kOut}, {kIn, kOut, kOut, kOut},
    {kOut, kOut, kOut, kOut}, {kIn, kIn, kOut, kOut},
    {kOut, kOut, kOut, kOut}, {kIn, kOut, kIn, kOut},
    {kOut, kOut, kOut, kOut}, {kIn, kIn, kIn, kIn}};

// Step 1a, vectorised: projects one source row (padded to whole vectors)
// into the target. Same float operations in the same order as the scalar
// definition in the header comment, so results do not depend on the lanes.
// Per source pixel it stores the high word of its z-buffer key (the target
// depth's bits, 0xffffffff = no splat), the z-buffer offset of the
// footprint's first cell, its shape code (kCellMasks, -1 = larger than
// 2x2) and its inclusive pixel bounds (for the larger ones).
struct Projector {
  cv::v_float32x4 row_x, row_y, row_z, t_x, t_y, t_z, fx, fy, cx, cy;
  cv::v_float32x4 ratio_u, ratio_v, max_f, min_z, half, margin, lo, u_hi, v_hi,
      offset, round, inf, zero, one_f, stride_f;
  cv::v_int32x4 int_offset, one, two, four, minus_one, w_max, h_max, izero;

  struct Out {
    uint32_t* depth_bits;
    int32_t *cell, *shape, *u0, *u1, *v0, *v1;
  };

  void Row(const float* depth, const float* col_x, const float* col_y,
           const float* col_z, int begin, int n, const Out& out) const {
    using cv::v_float32x4;
    using cv::v_int32x4;
    for (int u = begin; u < n; u += kLanes) {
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
                        const v_int32x4& max_index, v_int32x4* lo_out,
                        v_int32x4* hi_out) {
        v_int32x4 a = cv::v_trunc(c - h + offset) - int_offset + one;
        v_int32x4 b = cv::v_trunc(c + h + offset) - int_offset;
        const v_int32x4 nearest = cv::v_trunc(c + round + offset) - int_offset;
        const v_int32x4 none = a > b;
        a = cv::v_max(cv::v_select(none, nearest, a), izero);
        b = cv::v_min(cv::v_select(none, nearest, b), max_index);
        // Invalid lanes get an empty footprint at the origin.
        *lo_out = cv::v_select(invalid, one, a);
        *hi_out = cv::v_select(invalid, izero, b);
      };
      v_int32x4 x0, x1, y0, y1;
      bounds(ut, hu, w_max, &x0, &x1);
      bounds(vt, hv, h_max, &y0, &y1);
      cv::v_store(out.u0 + u, x0);
      cv::v_store(out.u1 + u, x1);
      cv::v_store(out.v0 + u, y0);
      cv::v_store(out.v1 + u, y1);
      // Exact in float for images below 2^24 cells.
      cv::v_store(out.cell + u, cv::v_round(cv::v_cvt_f32(y0) * stride_f +
                                            cv::v_cvt_f32(x0)));
      const v_int32x4 dx = x1 - x0, dy = y1 - y0;
      // Clamping to the image can leave a valid point's footprint empty.
      const v_int32x4 any = (dx > minus_one) & (dy > minus_one);
      const v_int32x4 shape =
          (any & one) | ((dx == one) & two) | ((dy == one) & four);
      cv::v_store(out.shape + u,
                  cv::v_select((dx > one) | (dy > one), minus_one, shape));
      cv::v_store(out.depth_bits + u,
                  cv::v_select(cv::v_reinterpret_as_u32(ok),
                               cv::v_reinterpret_as_u32(pz),
                               cv::v_setall_u32(0xffffffffu)));
    }
  }
};

// The same projection eight pixels at a time, for CPUs with AVX2 (chosen
// at run time). Operation for operation the same as Projector::Row (no FMA
// contraction: the "fma" target is not enabled), so results are bitwise
// identical; returns the first column left for Projector::Row.
struct ProjectorScalars {
  float row_x, row_y, row_z, t_x, t_y, t_z, fx, fy, cx, cy, ratio_u, ratio_v,
      max_f, min_z, u_hi, v_hi, offset, stride;
  int int_offset, w_max, h_max;
};

#define RIR_AVX2 __attribute__((target("avx2"), always_inline)) inline
RIR_AVX2 __m256 Avx2Coord(const __m256& z_s, const float* col,
                          const __m256& row, const __m256& t) {
  return _mm256_add_ps(
      _mm256_mul_ps(z_s, _mm256_add_ps(_mm256_loadu_ps(col), row)), t);
}
RIR_AVX2 __m256 Avx2HalfSize(const __m256& ratio, const __m256& z_s,
                             const __m256& inv_z, const __m256& max_f) {
  return _mm256_add_ps(
      _mm256_mul_ps(
          _mm256_set1_ps(0.5f),
          _mm256_min_ps(max_f,
                        _mm256_mul_ps(_mm256_mul_ps(ratio, z_s), inv_z))),
      _mm256_set1_ps(kSplatMargin_px));
}
RIR_AVX2 __m256i Avx2Floor(const __m256& x, const __m256& offset,
                           const __m256i& int_offset) {
  return _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(x, offset)),
                          int_offset);
}
RIR_AVX2 void Avx2Bounds(const __m256& c, const __m256& h, const __m256i& max_i,
                         const __m256i& invalid, const __m256& offset,
                         const __m256i& int_offset, __m256i* lo_out,
                         __m256i* hi_out) {
  const __m256i one = _mm256_set1_epi32(1), izero = _mm256_setzero_si256();
  __m256i a =
      _mm256_add_epi32(Avx2Floor(_mm256_sub_ps(c, h), offset, int_offset), one);
  __m256i b = Avx2Floor(_mm256_add_ps(c, h), offset, int_offset);
  const __m256i nearest =
      Avx2Floor(_mm256_add_ps(c, _mm256_set1_ps(0.5f)), offset, int_offset);
  const __m256i none = _mm256_cmpgt_epi32(a, b);
  a = _mm256_max_epi32(_mm256_blendv_epi8(a, nearest, none), izero);
  b = _mm256_min_epi32(_mm256_blendv_epi8(b, nearest, none), max_i);
  *lo_out = _mm256_blendv_epi8(a, one, invalid);
  *hi_out = _mm256_blendv_epi8(b, izero, invalid);
}

__attribute__((target("avx2"))) int ProjectRowAvx2(
    const ProjectorScalars& k, const float* depth, const float* col_x,
    const float* col_y, const float* col_z, int n, const Projector::Out& out) {
  const __m256 row_x = _mm256_set1_ps(k.row_x), row_y = _mm256_set1_ps(k.row_y),
               row_z = _mm256_set1_ps(k.row_z), t_x = _mm256_set1_ps(k.t_x),
               t_y = _mm256_set1_ps(k.t_y), t_z = _mm256_set1_ps(k.t_z),
               fx = _mm256_set1_ps(k.fx), fy = _mm256_set1_ps(k.fy),
               cx = _mm256_set1_ps(k.cx), cy = _mm256_set1_ps(k.cy),
               ratio_u = _mm256_set1_ps(k.ratio_u),
               ratio_v = _mm256_set1_ps(k.ratio_v),
               max_f = _mm256_set1_ps(k.max_f), min_z = _mm256_set1_ps(k.min_z),
               half = _mm256_set1_ps(0.5f),
               margin = _mm256_set1_ps(kSplatMargin_px),
               lo = _mm256_set1_ps(-0.5f), u_hi = _mm256_set1_ps(k.u_hi),
               v_hi = _mm256_set1_ps(k.v_hi), offset = _mm256_set1_ps(k.offset),
               inf = _mm256_set1_ps(std::numeric_limits<float>::infinity()),
               zero = _mm256_setzero_ps(), one_f = _mm256_set1_ps(1.0f),
               stride_f = _mm256_set1_ps(k.stride);
  const __m256i int_offset = _mm256_set1_epi32(k.int_offset),
                one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2),
                four = _mm256_set1_epi32(4), minus_one = _mm256_set1_epi32(-1),
                w_max = _mm256_set1_epi32(k.w_max),
                h_max = _mm256_set1_epi32(k.h_max),
                izero = _mm256_setzero_si256();
  int u = 0;
  for (; u + 8 <= n; u += 8) {
    const __m256 z_s = _mm256_loadu_ps(depth + u);
    __m256 ok = _mm256_and_ps(_mm256_cmp_ps(z_s, zero, _CMP_GT_OS),
                              _mm256_cmp_ps(z_s, inf, _CMP_LT_OS));
    const __m256 px = Avx2Coord(z_s, col_x + u, row_x, t_x);
    const __m256 py = Avx2Coord(z_s, col_y + u, row_y, t_y);
    const __m256 pz = Avx2Coord(z_s, col_z + u, row_z, t_z);
    ok = _mm256_and_ps(ok, _mm256_cmp_ps(pz, min_z, _CMP_GE_OS));
    const __m256 inv_z = _mm256_div_ps(one_f, pz);
    const __m256 ut =
        _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fx, px), inv_z), cx);
    const __m256 vt =
        _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fy, py), inv_z), cy);
    const __m256 hu = Avx2HalfSize(ratio_u, z_s, inv_z, max_f);
    const __m256 hv = Avx2HalfSize(ratio_v, z_s, inv_z, max_f);
    ok = _mm256_and_ps(
        _mm256_and_ps(_mm256_and_ps(ok, _mm256_cmp_ps(_mm256_add_ps(ut, hu), lo,
                                                      _CMP_GE_OS)),
                      _mm256_cmp_ps(_mm256_sub_ps(ut, hu), u_hi, _CMP_LT_OS)),
        _mm256_and_ps(_mm256_cmp_ps(_mm256_add_ps(vt, hv), lo, _CMP_GE_OS),
                      _mm256_cmp_ps(_mm256_sub_ps(vt, hv), v_hi, _CMP_LT_OS)));
    const __m256i ok_i = _mm256_castps_si256(ok);
    const __m256i invalid = _mm256_cmpeq_epi32(ok_i, izero);
    __m256i x0, x1, y0, y1;
    Avx2Bounds(ut, hu, w_max, invalid, offset, int_offset, &x0, &x1);
    Avx2Bounds(vt, hv, h_max, invalid, offset, int_offset, &y0, &y1);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.u0 + u), x0);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.u1 + u), x1);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.v0 + u), y0);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.v1 + u), y1);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.cell + u),
                        _mm256_cvtps_epi32(_mm256_add_ps(
                            _mm256_mul_ps(_mm256_cvtepi32_ps(y0), stride_f),
                            _mm256_cvtepi32_ps(x0))));
    const __m256i dx = _mm256_sub_epi32(x1, x0), dy = _mm256_sub_epi32(y1, y0);
    const __m256i any = _mm256_and_si256(_mm256_cmpgt_epi32(dx, minus_one),
                                         _mm256_cmpgt_epi32(dy, minus_one));
    const __m256i shape = _mm256_or_si256(
        _mm256_or_si256(_mm256_and_si256(any, one),
                        _mm256_and_si256(_mm256_cmpeq_epi32(dx, one), two)),
        _mm256_and_si256(_mm256_cmpeq_epi32(dy, one), four));
    const __m256i large = _mm256_or_si256(_mm256_cmpgt_epi32(dx, one),
                                          _mm256_cmpgt_epi32(dy, one));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.shape + u),
                        _mm256_blendv_epi8(shape, minus_one, large));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(out.depth_bits + u),
        _mm256_blendv_epi8(minus_one, _mm256_castps_si256(pz), ok_i));
  }
  return u;
}
#undef RIR_AVX2

bool UseAvx2() {
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  return has_avx2 && g_allow_avx2.load(std::memory_order_relaxed);
}

// Step 1b + 2: writes one projected source row into the z-buffer. Most
// footprints are at most 2x2 pixels: those take four branch-free min
// updates (cells outside the footprint get kEmpty, a no-op), which beats
// data-dependent branches on the footprint's shape.
void SplatRow(const Scratch& s, uint32_t row_index, int n, ZKey* zbuf,
              int stride) {
  for (int u = 0; u < n; ++u) {
    const uint32_t depth_bits = s.depth_bits[u];
    if (depth_bits == 0xffffffffu) continue;
    const ZKey key = (static_cast<ZKey>(depth_bits) << 32) | (row_index + u);
    ZKey* c = zbuf + s.cell[u];
    // The row below the footprint is usually the next source row's
    // second row: its first touch would otherwise stall on memory.
    __builtin_prefetch(c + 2 * stride, 1);
    const int shape = s.shape[u];
    if (shape >= 0) {
      const ZKey* mask = kCellMasks[shape];
      c[0] = std::min(c[0], key | mask[0]);
      c[1] = std::min(c[1], key | mask[1]);
      c[stride] = std::min(c[stride], key | mask[2]);
      c[stride + 1] = std::min(c[stride + 1], key | mask[3]);
      continue;
    }
    const int x0 = s.u0[u], x1 = s.u1[u], y0 = s.v0[u], y1 = s.v1[u];
    for (int y = y0; y <= y1; ++y, c += stride) {
      for (int x = 0; x <= x1 - x0; ++x) c[x] = std::min(c[x], key);
    }
  }
}

// The lowest target row that source row v can write to, for every v (h =
// none). The target row of a source pixel is a ratio of functions linear in
// the column and in the depth, hence monotonic in each, so over the row's
// columns and its range of valid depths it is extreme at one of the four
// corners, provided the point stays in front of the target camera there
// (else the row may reach anywhere: 0). The margin covers the footprint
// and float-vs-double rounding, so the bound is conservative.
void LowestReachedRows(const Camera& src, const cv::Mat& depth_m,
                       const Camera& dst, const Rigid3d& target_from_source,
                       const WarpOptions& options, std::vector<int>* lowest) {
  lowest->assign(src.height, dst.height);
  const double margin_px = 0.5 * options.max_splat_px + kSplatMargin_px + 3;
  const cv::v_float32x4 zero = cv::v_setzero_f32();
  const cv::v_float32x4 inf =
      cv::v_setall_f32(std::numeric_limits<float>::infinity());
  for (int v = 0; v < src.height; ++v) {
    const float* depth = depth_m.ptr<float>(v);
    cv::v_float32x4 lo4 = inf, hi4 = zero;
    int u = 0;
    for (; u + kLanes <= src.width; u += kLanes) {
      const cv::v_float32x4 z = cv::v_load(depth + u);
      const cv::v_float32x4 ok = (z > zero) & (z < inf);
      lo4 = cv::v_min(lo4, cv::v_select(ok, z, inf));
      hi4 = cv::v_max(hi4, cv::v_select(ok, z, zero));
    }
    float z_lo = cv::v_reduce_min(lo4), z_hi = cv::v_reduce_max(hi4);
    for (; u < src.width; ++u) {
      if (depth[u] > 0 && depth[u] < std::numeric_limits<float>::infinity()) {
        z_lo = std::min(z_lo, depth[u]);
        z_hi = std::max(z_hi, depth[u]);
      }
    }
    if (!(z_lo <= z_hi)) continue;  // no valid depth: reaches nothing
    double v_lo = std::numeric_limits<double>::infinity();
    for (const double z :
         {static_cast<double>(z_lo), static_cast<double>(z_hi)}) {
      for (const int col : {0, src.width - 1}) {
        const Eigen::Vector3d p =
            target_from_source * BackProject(src, col, v, z);
        v_lo = p.z() > 1e-9 ? std::min(v_lo, dst.fy * p.y() / p.z() + dst.cy)
                            : -std::numeric_limits<double>::infinity();
      }
    }
    (*lowest)[v] = static_cast<int>(std::clamp(
        std::floor(v_lo - margin_px), 0.0, static_cast<double>(dst.height)));
  }
}

}  // namespace

void SplatSource(const Camera& src, const cv::Mat& depth_m, const Camera& dst,
                 const Rigid3d& target_from_source, const WarpOptions& options,
                 WarpScratch* s, const std::function<void(int)>& done_before) {
  std::vector<int>& final_before = s->final_before;
  LowestReachedRows(src, depth_m, dst, target_from_source, options,
                    &final_before);
  final_before.push_back(dst.height);  // after the last row: all final
  for (int v = src.height - 1; v >= 0; --v)
    final_before[v] = std::min(final_before[v], final_before[v + 1]);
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
  for (auto* v : {&s->cell, &s->shape, &s->u0, &s->u1, &s->v0, &s->v1})
    v->resize(n);
  s->depth_bits.resize(n);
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
  p.two = cv::v_setall_s32(2);
  p.four = cv::v_setall_s32(4);
  p.minus_one = cv::v_setall_s32(-1);
  p.stride_f = cv::v_setall_f32(static_cast<float>(s->stride));
  const Projector::Out out{
      s->depth_bits.data(), s->cell.data(), s->shape.data(), s->u0.data(),
      s->u1.data(),         s->v0.data(),   s->v1.data()};

  const bool avx2 = UseAvx2();
  ProjectorScalars scalars{0,
                           0,
                           0,
                           t.x(),
                           t.y(),
                           t.z(),
                           static_cast<float>(dst.fx),
                           static_cast<float>(dst.fy),
                           static_cast<float>(dst.cx),
                           static_cast<float>(dst.cy),
                           static_cast<float>(dst.fx / src.fx),
                           static_cast<float>(dst.fy / src.fy),
                           static_cast<float>(options.max_splat_px),
                           static_cast<float>(options.min_depth_m),
                           dst.width - 0.5f,
                           dst.height - 0.5f,
                           static_cast<float>(int_offset),
                           static_cast<float>(s->stride),
                           int_offset,
                           dst.width - 1,
                           dst.height - 1};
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
    int begin = 0;
    if (avx2) {
      scalars.row_x = row_part.x();
      scalars.row_y = row_part.y();
      scalars.row_z = row_part.z();
      begin = ProjectRowAvx2(scalars, depth, s->col_x.data(), s->col_y.data(),
                             s->col_z.data(), n, out);
    }
    p.Row(depth, s->col_x.data(), s->col_y.data(), s->col_z.data(), begin, n,
          out);
    SplatRow(*s, static_cast<uint32_t>(v) * src.width, src.width,
             s->zbuf.data(), s->stride);
    done_before(final_before[v + 1]);
  }
}

}  // namespace warp_internal

void SetWarpAvx2ForTesting(bool allow) {
  warp_internal::g_allow_avx2.store(allow, std::memory_order_relaxed);
}

}  // namespace rir
