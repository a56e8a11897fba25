#pragma once
// Internals shared by warp.cc (resolve: hole filling and outputs) and
// warp_splat.cc (projection and z-buffer splatting). Not a public API.

#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>
#include <vector>

#include "engine/vision/types.h"
#include "engine/vision/geometry/warp.h"

namespace rir {
namespace warp_internal {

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

constexpr int kLanes = cv::v_float32x4::nlanes;

}  // namespace warp_internal

// Buffers kept between calls (in a WarpWorkspace), so that a warp allocates
// nothing once the sizes are known. The z-buffer has two guard columns and two
// guard rows (stride width + 2): the 2x2 splat below may address them, always
// with warp_internal::kEmpty, so they stay empty. Invariant between calls:
// every cell of `zbuf` is warp_internal::kEmpty (the resolve pass empties each
// row once it is done with it, which is cheaper than clearing 8 bytes a pixel
// in a separate pass).
struct WarpScratch {
  using ZKey = warp_internal::ZKey;
  std::vector<ZKey> zbuf;
  int width = 0, height = 0, stride = 0;
  // One source row, projected: target depth (0 = no splat) and the
  // footprint's inclusive pixel bounds.
  std::vector<uint32_t> depth_bits;
  std::vector<int32_t> cell, shape, u0, u1, v0, v1;
  // Source ray parts per column, x / y / z, padded to whole SIMD vectors.
  std::vector<float> col_x, col_y, col_z, depth_tail;
  // Hole filling: three rows of target depth as floats (+inf = empty) and
  // one row of "may need a pair" flags, padded to whole vectors.
  std::vector<float> depth_rows;
  std::vector<uint32_t> need_pair;
  // Per source row: the lowest target row it or any later row writes to.
  std::vector<int> final_before;
  // One target row of keys after hole filling.
  std::vector<ZKey> row_keys;

  ZKey* Row(int v) { return zbuf.data() + static_cast<size_t>(v) * stride; }
  void Prepare(int w, int h) {
    if (w == width && h == height) return;
    width = w;
    height = h;
    stride = w + 2;
    zbuf.assign(static_cast<size_t>(stride) * (h + 2), warp_internal::kEmpty);
  }
};

namespace warp_internal {

// Steps 1 + 2 (warp.h) for the whole source image into s->zbuf. After each
// source row, done_before(r) is called with r such that no later source row
// writes to target rows < r, so those rows may be resolved already.
void SplatSource(const Camera& src, const cv::Mat& depth_m, const Camera& dst,
                 const Rigid3d& target_from_source, const WarpOptions& options,
                 WarpScratch* s, const std::function<void(int)>& done_before);

}  // namespace warp_internal
}  // namespace rir
