#include "engine/vision/geometry/warp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <opencv2/core/hal/intrin.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/vision/camera_model.h"
#include "engine/vision/geometry/warp_internal.h"

namespace rir {
namespace {

using warp_internal::kEmpty;
using warp_internal::KeyDepth;
using warp_internal::KeyIndex;
using warp_internal::kLanes;
using warp_internal::MakeKey;
using warp_internal::ZKey;
using Scratch = WarpScratch;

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

// Step 3 for the whole target, one row at a time and in order: Row(v)
// returns the final keys of target row v. Which pixels can a pair change?
// Only those with a neighbour nearer than depth / (1 + jump) (or any
// neighbour, for an empty pixel): found four pixels at a time on float
// depth rows (+inf = empty), so that most pixels skip BestPair. Exact,
// since positive floats order like their bits. Rows are emptied once the
// last reader is done with them (Scratch's invariant).
class Resolver {
 public:
  Resolver(const WarpOptions& options, int w, int h, Scratch* s)
      : s_(*s),
        w_(w),
        h_(h),
        jump_(static_cast<float>(options.max_relative_depth_jump)),
        fill_(options.fill_holes && w >= 3 && h >= 3),
        padded_w_((w + 2 + kLanes - 1) / kLanes * kLanes + kLanes),
        pair_factor_(cv::v_setall_f32(1.0f / (1.0f + jump_))) {
    if (!fill_) return;
    s_.depth_rows.resize(3 * static_cast<size_t>(padded_w_));
    s_.need_pair.resize(padded_w_);
    s_.row_keys.resize(w);
  }

  const ZKey* Row(int v) {
    // Row v - 2 was last read (as a neighbour) by row v - 1.
    if (v >= 2) std::fill_n(s_.Row(v - 2), w_, kEmpty);
    const ZKey* line = s_.Row(v);
    if (fill_ && v == 0) {
      ExtractDepth(0);
      ExtractDepth(1);
    }
    if (!fill_ || v == 0 || v == h_ - 1) return line;
    ExtractDepth(v + 1);
    FindCandidates(v);
    ZKey* keys = s_.row_keys.data();
    std::copy(line, line + w_, keys);
    const uint32_t* need = s_.need_pair.data();
    for (int u = 1; u < w_ - 1; u += kLanes) {
      unsigned mask = static_cast<unsigned>(
          cv::v_signmask(cv::v_reinterpret_as_f32(cv::v_load(need + u))));
      while (mask != 0) {
        const int x = u + __builtin_ctz(mask);
        mask &= mask - 1;
        if (x >= w_ - 1) break;
        const ZKey pair = BestPair(line + x, s_.stride, jump_);
        const ZKey key = keys[x];
        if (pair != kEmpty &&
            (key == kEmpty ||
             KeyDepth(key) > KeyDepth(pair) * (1.0f + jump_))) {
          keys[x] = pair;
        }
      }
    }
    return keys;
  }

  // Empties the rows not emptied by Row().
  void Finish() {
    for (int v = std::max(0, h_ - 2); v < h_; ++v)
      std::fill_n(s_.Row(v), w_, kEmpty);
  }

 private:
  float* DepthRow(int row) {
    return s_.depth_rows.data() + static_cast<size_t>(row % 3) * padded_w_;
  }
  void ExtractDepth(int row) {
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
                  "ExtractDepth reads the high half of a key as word 1");
    // The high halves of the keys (the odd 32-bit words); reads up to a
    // vector past the row, into the guard cells or the next row, which only
    // fills padding.
    const uint32_t* words = reinterpret_cast<const uint32_t*>(s_.Row(row));
    float* out = DepthRow(row);
    const cv::v_uint32x4 empty_bits = cv::v_setall_u32(0xffffffffu);
    const cv::v_uint32x4 inf_bits = cv::v_setall_u32(0x7f800000u);
    for (int u = 0; u < w_; u += kLanes) {
      cv::v_uint32x4 lo, hi;
      cv::v_load_deinterleave(words + 2 * u, lo, hi);
      hi = cv::v_select(hi == empty_bits, inf_bits, hi);
      cv::v_store(out + u, cv::v_reinterpret_as_f32(hi));
    }
  }
  void FindCandidates(int row) {
    using cv::v_load;
    using cv::v_min;
    const float* up = DepthRow(row - 1);
    const float* mid = DepthRow(row);
    const float* down = DepthRow(row + 1);
    uint32_t* need = s_.need_pair.data();
    for (int u = 1; u < w_ - 1; u += kLanes) {
      const cv::v_float32x4 nearest =
          v_min(v_min(v_min(v_load(up + u - 1), v_load(up + u)),
                      v_min(v_load(up + u + 1), v_load(mid + u - 1))),
                v_min(v_min(v_load(mid + u + 1), v_load(down + u - 1)),
                      v_min(v_load(down + u), v_load(down + u + 1))));
      cv::v_store(need + u, cv::v_reinterpret_as_u32(
                                nearest < v_load(mid + u) * pair_factor_));
    }
  }

  Scratch& s_;
  const int w_, h_;
  const float jump_;
  const bool fill_;
  const int padded_w_;
  const cv::v_float32x4 pair_factor_;
};

// Writes depth, validity and source index of one target row from its keys,
// 16 pixels at a time: a key's high word is the depth's bit pattern and its
// low word the index, and kEmpty's low word is already -1. Returns the
// number of valid pixels.
int WriteKeys(const ZKey* keys, int w, float* depth_out, uint8_t* valid_out,
              int32_t* index_out) {
  const uint32_t* words = reinterpret_cast<const uint32_t*>(keys);
  const cv::v_uint32x4 empty_bits = cv::v_setall_u32(0xffffffffu);
  const cv::v_uint32x4 zero = cv::v_setzero_u32();
  int count = 0, u = 0;
  for (; u + 16 <= w; u += 16) {
    cv::v_uint32x4 valid[4];
    for (int k = 0; k < 4; ++k) {
      cv::v_uint32x4 lo, hi;
      cv::v_load_deinterleave(words + 2 * (u + 4 * k), lo, hi);
      const cv::v_uint32x4 empty = hi == empty_bits;
      cv::v_store(reinterpret_cast<uint32_t*>(depth_out) + u + 4 * k,
                  cv::v_select(empty, zero, hi));
      cv::v_store(reinterpret_cast<uint32_t*>(index_out) + u + 4 * k, lo);
      valid[k] = ~empty;
    }
    const cv::v_uint8x16 bytes =
        cv::v_pack_b(valid[0], valid[1], valid[2], valid[3]);
    cv::v_store(valid_out + u, bytes);
    count -= cv::v_reduce_sum(cv::v_reinterpret_as_s32(valid[0]) +
                              cv::v_reinterpret_as_s32(valid[1]) +
                              cv::v_reinterpret_as_s32(valid[2]) +
                              cv::v_reinterpret_as_s32(valid[3]));
  }
  for (; u < w; ++u) {
    const ZKey key = keys[u];
    const bool ok = key != kEmpty;
    depth_out[u] = ok ? KeyDepth(key) : 0.0f;
    valid_out[u] = ok ? 255 : 0;
    index_out[u] = KeyIndex(key);
    count += ok;
  }
  return count;
}

// The winners' colour and labels, gathered once per target pixel (either
// source may be null). Branch-free: invalid pixels read source pixel 0 and
// write zeros.
void Gather(const int32_t* index, int w, const cv::Vec3b* color_in,
            const int32_t* labels_in, cv::Vec3b* color_out,
            int32_t* labels_out) {
  if (color_in != nullptr && labels_in != nullptr) {
    for (int u = 0; u < w; ++u) {
      const bool ok = index[u] >= 0;
      const int32_t i = ok ? index[u] : 0;
      const cv::Vec3b color = color_in[i];
      const int32_t label = labels_in[i];
      color_out[u] = ok ? color : cv::Vec3b(0, 0, 0);
      labels_out[u] = ok ? label : 0;
    }
  } else if (color_in != nullptr) {
    for (int u = 0; u < w; ++u) {
      const bool ok = index[u] >= 0;
      const cv::Vec3b color = color_in[ok ? index[u] : 0];
      color_out[u] = ok ? color : cv::Vec3b(0, 0, 0);
    }
  } else if (labels_in != nullptr) {
    for (int u = 0; u < w; ++u) {
      const bool ok = index[u] >= 0;
      const int32_t label = labels_in[ok ? index[u] : 0];
      labels_out[u] = ok ? label : 0;
    }
  }
}

}  // namespace

Status WarpOptions::Check() const {
  std::ostringstream m;
  m << "Invalid WarpOptions. ";
  if (max_splat_px < 1) {
    m << "max_splat_px = " << max_splat_px
      << ". Violated constraint: max_splat_px >= 1";
  } else if (!(max_relative_depth_jump > 0)) {
    m << "max_relative_depth_jump = " << max_relative_depth_jump
      << ". Violated constraint: max_relative_depth_jump > 0";
  } else if (!(min_depth_m > 0)) {
    m << "min_depth_m = " << min_depth_m
      << ". Violated constraint: min_depth_m > 0";
  } else {
    return Status::Ok();
  }
  return InvalidArgumentError(m.str());
}

WarpWorkspace::WarpWorkspace() = default;
WarpWorkspace::~WarpWorkspace() = default;
WarpWorkspace::WarpWorkspace(WarpWorkspace&&) noexcept = default;
WarpWorkspace& WarpWorkspace::operator=(WarpWorkspace&&) noexcept = default;

Status WarpView(const Camera& source_camera, const Rigid3d& world_from_source,
                const cv::Mat& source_depth_m, const cv::Mat& source_color,
                const cv::Mat& source_labels, const Camera& target_camera,
                const Rigid3d& world_from_target, const WarpOptions& options,
                WarpResult* result) {
  thread_local WarpWorkspace workspace;
  return WarpView(source_camera, world_from_source, source_depth_m,
                  source_color, source_labels, target_camera, world_from_target,
                  options, &workspace, result);
}

Status WarpView(const Camera& source_camera, const Rigid3d& world_from_source,
                const cv::Mat& source_depth_m, const cv::Mat& source_color,
                const cv::Mat& source_labels, const Camera& target_camera,
                const Rigid3d& world_from_target, const WarpOptions& options,
                WarpWorkspace* workspace, WarpResult* result) {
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
  if (workspace->scratch_ == nullptr)
    workspace->scratch_ = std::make_unique<Scratch>();
  Scratch& scratch = *workspace->scratch_;
  scratch.Prepare(w, h);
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
  // Flat source arrays: source_index is row * width + col of them.
  const cv::Mat color_flat = has_color && !source_color.isContinuous()
                                 ? source_color.clone()
                                 : source_color;
  const cv::Mat labels_flat = has_labels && !source_labels.isContinuous()
                                  ? source_labels.clone()
                                  : source_labels;
  const cv::Vec3b* color_in = has_color ? color_flat.ptr<cv::Vec3b>() : nullptr;
  const int32_t* labels_in = has_labels ? labels_flat.ptr<int32_t>() : nullptr;

  // Target rows are resolved as soon as no later source row can reach them
  // or their neighbours, while their z-buffer rows are still in cache.
  Resolver resolver(options, w, h, &scratch);
  int num_valid = 0, next_row = 0;
  auto resolve_before = [&](int final_rows) {
    // Row r's hole filling reads rows r - 1 and r + 1.
    const int end = final_rows >= h ? h : final_rows - 1;
    for (; next_row < end; ++next_row) {
      const int v = next_row;
      const ZKey* keys = resolver.Row(v);
      int32_t* index_out = result->source_index.ptr<int32_t>(v);
      num_valid += WriteKeys(keys, w, result->depth_m.ptr<float>(v),
                             result->valid.ptr<uint8_t>(v), index_out);
      Gather(index_out, w, color_in, labels_in,
             has_color ? result->color.ptr<cv::Vec3b>(v) : nullptr,
             has_labels ? result->labels.ptr<int32_t>(v) : nullptr);
    }
  };
  const Rigid3d target_from_source =
      world_from_target.Inverse() * world_from_source;
  warp_internal::SplatSource(source_camera, source_depth_m, target_camera,
                             target_from_source, options, &scratch,
                             resolve_before);
  resolve_before(h);
  resolver.Finish();
  result->num_valid = num_valid;
  return Status::Ok();
}

StatusOr<WarpResult> WarpRgbd(const Camera& source_camera,
                              const Rigid3d& world_from_source,
                              const RgbdImage& source,
                              const LabelMap* source_labels,
                              const Camera& target_camera,
                              const Rigid3d& world_from_target,
                              const WarpOptions& options) {
  WarpResult result;
  RIR_RETURN_IF_ERROR(
      WarpView(source_camera, world_from_source, source.depth, source.color,
               source_labels ? source_labels->ids : cv::Mat(), target_camera,
               world_from_target, options, &result));
  return result;
}

}  // namespace rir
