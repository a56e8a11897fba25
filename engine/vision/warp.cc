#include "engine/vision/warp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "engine/vision/camera_model.h"

namespace rir {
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

// floor(x) for x > -offset, without a libm call or a branch on baseline
// x86-64: truncation of a positive number is its floor.
inline int FastFloor(float x, float offset, int int_offset) {
  return static_cast<int>(x + offset) - int_offset;
}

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

// Step 1 + 2: splat every valid source pixel into the z-buffer.
__attribute__((noinline)) void Splat(const Camera& src, const cv::Mat& depth_m,
                                     const Camera& dst,
                                     const Rigid3d& target_from_source,
                                     const WarpOptions& options,
                                     std::vector<ZKey>* zbuf) {
  const Eigen::Matrix3f r =
      target_from_source.rotation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = target_from_source.translation.cast<float>();
  // target point = z_s * (R * ray(u, v)) + t, with R * ray split into a
  // column part and a row part so the inner loop is a few multiply-adds.
  std::vector<Eigen::Vector3f> col_part(src.width);
  for (int u = 0; u < src.width; ++u) {
    col_part[u] = r.col(0) * static_cast<float>((u - src.cx) / src.fx);
  }
  const float fx = static_cast<float>(dst.fx), fy = static_cast<float>(dst.fy);
  const float cx = static_cast<float>(dst.cx), cy = static_cast<float>(dst.cy);
  const float ratio_u = static_cast<float>(dst.fx / src.fx);
  const float ratio_v = static_cast<float>(dst.fy / src.fy);
  const float max_f = static_cast<float>(options.max_splat_px);
  const float min_z = static_cast<float>(options.min_depth_m);
  const int w = dst.width, h = dst.height;
  const float u_hi = w - 0.5f, v_hi = h - 0.5f;
  // Every coordinate reaching FastFloor is > -1 - max_splat_px; a small
  // power of two keeps the float rounding of x + offset below 1e-3 px for
  // images up to 8k.
  int int_offset = 16;
  while (int_offset < options.max_splat_px + 2) int_offset *= 2;
  const float offset = static_cast<float>(int_offset);
  ZKey* buf = zbuf->data();

  for (int v = 0; v < src.height; ++v) {
    const float* d_row = depth_m.ptr<float>(v);
    const Eigen::Vector3f row_part =
        r.col(1) * static_cast<float>((v - src.cy) / src.fy) + r.col(2);
    const uint32_t row_index = static_cast<uint32_t>(v) * src.width;
    for (int u = 0; u < src.width; ++u) {
      const float z_s = d_row[u];
      // Also rejects NaN and +inf.
      if (!(z_s > 0.0f && z_s < std::numeric_limits<float>::infinity())) {
        continue;
      }
      const Eigen::Vector3f p = z_s * (col_part[u] + row_part) + t;
      if (!(p.z() >= min_z)) continue;
      const float inv_z = 1.0f / p.z();
      const float ut = fx * p.x() * inv_z + cx;
      const float vt = fy * p.y() * inv_z + cy;
      const float half_u =
          0.5f * std::min(max_f, ratio_u * z_s * inv_z) + kSplatMargin_px;
      const float half_v =
          0.5f * std::min(max_f, ratio_v * z_s * inv_z) + kSplatMargin_px;
      if (!(ut + half_u >= -0.5f && ut - half_u < u_hi &&
            vt + half_v >= -0.5f && vt - half_v < v_hi)) {
        continue;
      }
      // Pixel centres c with |c - ut| <= half_u; the nearest if none.
      // ceil(a) = floor(a) + 1 unless a is an integer; the margin makes the
      // difference immaterial, so ceil(ut - half_u) = floor(...) + 1.
      int u0 = FastFloor(ut - half_u, offset, int_offset) + 1;
      int u1 = FastFloor(ut + half_u, offset, int_offset);
      int v0 = FastFloor(vt - half_v, offset, int_offset) + 1;
      int v1 = FastFloor(vt + half_v, offset, int_offset);
      if (u0 > u1) u0 = u1 = FastFloor(ut + 0.5f, offset, int_offset);
      if (v0 > v1) v0 = v1 = FastFloor(vt + 0.5f, offset, int_offset);
      u0 = std::max(u0, 0);
      v0 = std::max(v0, 0);
      u1 = std::min(u1, w - 1);
      v1 = std::min(v1, h - 1);
      const ZKey key = MakeKey(p.z(), row_index + u);
      if (u0 == u1 && v0 == v1) {  // the common case, without loop set-up
        ZKey& cell = buf[static_cast<size_t>(v0) * w + u0];
        if (key < cell) cell = key;
        continue;
      }
      for (int y = v0; y <= v1; ++y) {
        ZKey* line = buf + static_cast<size_t>(y) * w;
        for (int x = u0; x <= u1; ++x) {
          if (key < line[x]) line[x] = key;
        }
      }
    }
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

Status WarpView(const Camera& source_camera, const Rigid3d& world_from_source,
                const cv::Mat& source_depth_m, const cv::Mat& source_color,
                const cv::Mat& source_labels, const Camera& target_camera,
                const Rigid3d& world_from_target, const WarpOptions& options,
                WarpResult* result) {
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
  thread_local std::vector<ZKey> zbuf;
  zbuf.assign(static_cast<size_t>(w) * h, kEmpty);
  const Rigid3d target_from_source =
      world_from_target.Inverse() * world_from_source;
  Splat(source_camera, source_depth_m, target_camera, target_from_source,
        options, &zbuf);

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
  thread_local std::vector<ZKey> hmin_storage;
  hmin_storage.resize(fill ? 3 * static_cast<size_t>(w) : 0);
  auto hmin_row = [&](int row) {
    return hmin_storage.data() + static_cast<size_t>(row % 3) * w;
  };
  auto compute_hmin = [&](int row) {
    const ZKey* z = zbuf.data() + static_cast<size_t>(row) * w;
    ZKey* out = hmin_row(row);
    for (int u = 1; u < w - 1; ++u) {
      out[u] = std::min(std::min(z[u - 1], z[u]), z[u + 1]);
    }
  };
  if (fill) {
    compute_hmin(0);
    compute_hmin(1);
  }
  int num_valid = 0;
  for (int v = 0; v < h; ++v) {
    const ZKey* line = zbuf.data() + static_cast<size_t>(v) * w;
    float* d_out = result->depth_m.ptr<float>(v);
    uint8_t* valid_out = result->valid.ptr<uint8_t>(v);
    int32_t* index_out = result->source_index.ptr<int32_t>(v);
    cv::Vec3b* color_out =
        has_color ? result->color.ptr<cv::Vec3b>(v) : nullptr;
    int32_t* label_out = has_labels ? result->labels.ptr<int32_t>(v) : nullptr;
    const bool interior_row = fill && v > 0 && v < h - 1;
    if (interior_row) compute_hmin(v + 1);
    const ZKey* hmin_up = interior_row ? hmin_row(v - 1) : nullptr;
    const ZKey* hmin_down = interior_row ? hmin_row(v + 1) : nullptr;
    for (int u = 0; u < w; ++u) {
      ZKey key = line[u];
      if (interior_row && u > 0 && u < w - 1) {
        // A pair can only win if both of its pixels are nearer than
        // depth / (1 + jump): test that on the nearest neighbour first,
        // with integer compares, so that most pixels skip BestPair.
        const ZKey nearest = std::min(std::min(hmin_up[u], hmin_down[u]),
                                      std::min(line[u - 1], line[u + 1]));
        if (nearest != kEmpty &&
            (key == kEmpty ||
             nearest < MakeKey(KeyDepth(key) * inv_one_plus_jump, 0))) {
          const ZKey pair = BestPair(line + u, w, jump);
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
  }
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
