// WarpView (vectorised, banded, with an AVX2 path) against a straightforward
// scalar implementation of the contract in warp.h, written here from the
// header's definition: same float formula, one source pixel at a time, a
// full z-buffer, hole filling without the candidate pre-filter. Every
// output must be bitwise identical, on real 7-Scenes warps and on odd
// target sizes and options.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "engine/vision/geometry/warp.h"

namespace rir {
namespace {

constexpr uint64_t kEmpty = std::numeric_limits<uint64_t>::max();

uint64_t Key(float z, uint32_t index) {
  uint32_t bits;
  std::memcpy(&bits, &z, sizeof(bits));
  return (static_cast<uint64_t>(bits) << 32) | index;
}
float Depth(uint64_t key) {
  const uint32_t bits = static_cast<uint32_t>(key >> 32);
  float z;
  std::memcpy(&z, &bits, sizeof(z));
  return z;
}

WarpResult ReferenceWarp(const Camera& src, const Rigid3d& world_from_source,
                         const cv::Mat& depth, const cv::Mat& color,
                         const cv::Mat& labels, const Camera& dst,
                         const Rigid3d& world_from_target,
                         const WarpOptions& o) {
  const Rigid3d target_from_source =
      world_from_target.Inverse() * world_from_source;
  const Eigen::Matrix3f r =
      target_from_source.rotation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = target_from_source.translation.cast<float>();
  const int w = dst.width, h = dst.height;
  const float fx = dst.fx, fy = dst.fy, cx = dst.cx, cy = dst.cy;
  const float ratio_u = dst.fx / src.fx, ratio_v = dst.fy / src.fy;
  const float max_f = o.max_splat_px, min_z = o.min_depth_m;
  int offset = 16;  // floor(x) = int(x + offset) - offset for x > -offset
  while (offset < o.max_splat_px + 2) offset *= 2;
  const float offset_f = offset;
  auto floor_i = [&](float x) {
    return static_cast<int>(x + offset_f) - offset;
  };
  std::vector<uint64_t> zbuf(static_cast<size_t>(w) * h, kEmpty);
  for (int v = 0; v < src.height; ++v) {
    const Eigen::Vector3f row =
        r.col(1) * static_cast<float>((v - src.cy) / src.fy) + r.col(2);
    for (int u = 0; u < src.width; ++u) {
      const Eigen::Vector3f col =
          r.col(0) * static_cast<float>((u - src.cx) / src.fx);
      const float z = depth.at<float>(v, u);
      if (!(z > 0 && z < std::numeric_limits<float>::infinity())) continue;
      const float px = z * (col.x() + row.x()) + t.x();
      const float py = z * (col.y() + row.y()) + t.y();
      const float pz = z * (col.z() + row.z()) + t.z();
      if (!(pz >= min_z)) continue;
      const float inv_z = 1.0f / pz;
      const float ut = fx * px * inv_z + cx, vt = fy * py * inv_z + cy;
      const float hu = 0.5f * std::min(max_f, ratio_u * z * inv_z) + 0.05f;
      const float hv = 0.5f * std::min(max_f, ratio_v * z * inv_z) + 0.05f;
      if (!(ut + hu >= -0.5f && ut - hu < w - 0.5f && vt + hv >= -0.5f &&
            vt - hv < h - 0.5f))
        continue;
      auto range = [&](float c, float half, int max_index, int* a, int* b) {
        *a = floor_i(c - half) + 1;
        *b = floor_i(c + half);
        if (*a > *b) *a = *b = floor_i(c + 0.5f);  // the nearest centre
        *a = std::max(*a, 0);
        *b = std::min(*b, max_index);
      };
      int x0, x1, y0, y1;
      range(ut, hu, w - 1, &x0, &x1);
      range(vt, hv, h - 1, &y0, &y1);
      const uint64_t key = Key(pz, v * src.width + u);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          zbuf[y * w + x] = std::min(zbuf[y * w + x], key);
    }
  }
  const float jump = o.max_relative_depth_jump;
  const bool fill = o.fill_holes && w >= 3 && h >= 3;
  WarpResult out;
  out.depth_m = cv::Mat(h, w, CV_32FC1);
  out.valid = cv::Mat(h, w, CV_8UC1);
  out.source_index = cv::Mat(h, w, CV_32SC1);
  if (!color.empty()) out.color = cv::Mat(h, w, CV_8UC3);
  if (!labels.empty()) out.labels = cv::Mat(h, w, CV_32SC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      uint64_t key = zbuf[v * w + u];
      if (fill && u > 0 && v > 0 && u < w - 1 && v < h - 1) {
        const int pairs[4][2] = {
            {-1, 1}, {-w, w}, {-w - 1, w + 1}, {-w + 1, w - 1}};
        float best_depth = std::numeric_limits<float>::infinity();
        uint64_t best = kEmpty;
        for (const auto& p : pairs) {
          const uint64_t ka = zbuf[v * w + u + p[0]],
                         kb = zbuf[v * w + u + p[1]];
          if (ka == kEmpty || kb == kEmpty) continue;
          const float a = Depth(ka), b = Depth(kb);
          if (std::abs(a - b) > jump * std::min(a, b)) continue;
          const float mean = 0.5f * (a + b);
          if (mean < best_depth) {
            best_depth = mean;
            best = Key(mean,
                       static_cast<uint32_t>((a <= b ? ka : kb) & 0xffffffffu));
          }
        }
        if (best != kEmpty &&
            (key == kEmpty || Depth(key) > Depth(best) * (1.0f + jump)))
          key = best;
      }
      const bool ok = key != kEmpty;
      const int32_t index = ok ? static_cast<int32_t>(key & 0xffffffffu) : -1;
      out.depth_m.at<float>(v, u) = ok ? Depth(key) : 0.0f;
      out.valid.at<uint8_t>(v, u) = ok ? 255 : 0;
      out.source_index.at<int32_t>(v, u) = index;
      out.num_valid += ok;
      if (!color.empty())
        out.color.at<cv::Vec3b>(v, u) =
            ok ? color.at<cv::Vec3b>(index / src.width, index % src.width)
               : cv::Vec3b(0, 0, 0);
      if (!labels.empty())
        out.labels.at<int32_t>(v, u) =
            ok ? labels.at<int32_t>(index / src.width, index % src.width) : 0;
    }
  }
  return out;
}

void Diff(const WarpResult& g, const WarpResult& r) {
  int n = 0;
  for (int v = 0; v < g.depth_m.rows; ++v)
    for (int u = 0; u < g.depth_m.cols; ++u)
      if (g.depth_m.at<float>(v, u) != r.depth_m.at<float>(v, u) && n++ < 5)
        fprintf(stderr, "diff at %d,%d got %.9g idx %d ref %.9g idx %d\n", u, v,
                g.depth_m.at<float>(v, u), g.source_index.at<int>(v, u),
                r.depth_m.at<float>(v, u), r.source_index.at<int>(v, u));
  fprintf(stderr, "%d diffs\n", n);
}
bool SameBits(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return a.empty() && b.empty();
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int v = 0; v < a.rows; ++v)
    if (std::memcmp(a.ptr(v), b.ptr(v), a.cols * a.elemSize()) != 0)
      return false;
  return true;
}

struct Frame {
  cv::Mat depth_m, color, labels;
  Rigid3d world_from_camera;
};

bool ReadFrame(const std::string& dir, int index, Frame* f) {
  char stem[64];
  std::snprintf(stem, sizeof(stem), "/frame-%06d", index);
  const std::string base = dir + stem;
  const cv::Mat mm = cv::imread(base + ".depth.png", cv::IMREAD_UNCHANGED);
  f->color = cv::imread(base + ".color.png", cv::IMREAD_COLOR);
  std::ifstream in(base + ".pose.txt");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i)
    if (!(in >> m(i / 4, i % 4))) return false;
  if (mm.type() != CV_16UC1 || f->color.size() != mm.size()) return false;
  mm.convertTo(f->depth_m, CV_32F, 1e-3);
  // Labels that differ per pixel, so that a wrong source index shows.
  f->labels.create(mm.size(), CV_32SC1);
  for (int v = 0; v < mm.rows; ++v)
    for (int u = 0; u < mm.cols; ++u)
      f->labels.at<int32_t>(v, u) = v * 1000 + u;
  f->world_from_camera = Rigid3d::FromMatrix(m);
  return true;
}

Camera Kinect(int width = 640, int height = 480) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 585.0 * width / 640.0;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

TEST(WarpEquivalenceTest, BitwiseEqualToReferenceOnRealFrames) {
  const char* root = std::getenv("RIR_DATA_DIR");
  const std::string dir =
      root ? std::string(root) + "/7scenes-redkitchen-a" : std::string();
  std::vector<Frame> frames;
  for (int i = 8; i <= 57 && !dir.empty(); i += 1) {
    Frame f;
    if (ReadFrame(dir, i, &f)) frames.push_back(std::move(f));
  }
  if (frames.size() < 40) {
    GTEST_SKIP() << "7-Scenes frames 8..57 not found under RIR_DATA_DIR ("
                 << (dir.empty() ? "unset" : dir) << ")";
  }
  WarpOptions no_fill, big_splat, small_splat;
  no_fill.fill_holes = false;
  big_splat.max_splat_px = 9;  // int offset 16 -> 32 in the truncation
  big_splat.max_relative_depth_jump = 0.1;
  small_splat.max_splat_px = 1;
  struct Case {
    Camera target;
    WarpOptions options;
  };
  // Odd target sizes exercise the row tails of every vector loop.
  const Case cases[] = {{Kinect(), WarpOptions()},
                        {Kinect(), no_fill},
                        {Kinect(), big_splat},
                        {Kinect(), small_splat},
                        {Kinect(333, 251), WarpOptions()},
                        {Kinect(1001, 750), WarpOptions()}};
  const Camera source = Kinect();
  WarpWorkspace workspace;
  int warps = 0;
  double compared_valid = 0, compared_pixels = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (const int step : {1, 7, 23}) {
      const size_t j = (i + step) % frames.size();
      const Case& c = cases[(i + step) % 6];
      const Frame& a = frames[i];
      const Frame& b = frames[j];
      const bool with_color = (i % 3) != 0, with_labels = (i % 4) != 1;
      const cv::Mat color = with_color ? a.color : cv::Mat();
      const cv::Mat labels = with_labels ? a.labels : cv::Mat();
      const WarpResult ref =
          ReferenceWarp(source, a.world_from_camera, a.depth_m, color, labels,
                        c.target, b.world_from_camera, c.options);
      for (const bool avx2 : {true, false}) {
        SetWarpAvx2ForTesting(avx2);
        WarpResult got;
        const Status s = WarpView(source, a.world_from_camera, a.depth_m, color,
                                  labels, c.target, b.world_from_camera,
                                  c.options, &workspace, &got);
        ASSERT_TRUE(s.ok()) << s;
        const std::string what = "frame " + std::to_string(i + 8) + " -> " +
                                 std::to_string(j + 8) + " into " +
                                 std::to_string(c.target.width) + "x" +
                                 std::to_string(c.target.height) +
                                 (avx2 ? " (AVX2 allowed)" : " (SSE only)");
        if (!SameBits(got.depth_m, ref.depth_m)) Diff(got, ref);
        ASSERT_TRUE(SameBits(got.depth_m, ref.depth_m)) << what;
        ASSERT_TRUE(SameBits(got.valid, ref.valid)) << what;
        ASSERT_TRUE(SameBits(got.source_index, ref.source_index)) << what;
        ASSERT_TRUE(SameBits(got.color, ref.color)) << what;
        ASSERT_TRUE(SameBits(got.labels, ref.labels)) << what;
        ASSERT_EQ(got.num_valid, ref.num_valid) << what;
        ++warps;
      }
      compared_valid += ref.num_valid;
      compared_pixels += c.target.width * c.target.height;
    }
  }
  SetWarpAvx2ForTesting(true);
  EXPECT_GE(warps, 240);
  // The comparison is about real content, not empty images.
  EXPECT_GT(compared_valid, 0.3 * compared_pixels);
}

// The thread_local form and a reused workspace give the same result as a
// fresh workspace, also when the target size changes between calls.
TEST(WarpEquivalenceTest, WorkspaceReuseAcrossSizes) {
  const Camera source = Kinect(64, 48);
  cv::Mat depth(48, 64, CV_32FC1);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u)
      depth.at<float>(v, u) = (u + v) % 11 == 0 ? 0.0f : 1.0f + 0.01f * u;
  Rigid3d moved;
  moved.translation = Eigen::Vector3d(0.05, -0.02, 0.1);
  WarpWorkspace reused;
  for (const Camera& target :
       {Kinect(64, 48), Kinect(37, 29), Kinect(64, 48)}) {
    const WarpResult ref =
        ReferenceWarp(source, Rigid3d(), depth, cv::Mat(), cv::Mat(), target,
                      moved, WarpOptions());
    ASSERT_GT(ref.num_valid, target.width * target.height / 2);
    WarpResult a, b;
    ASSERT_TRUE(WarpView(source, Rigid3d(), depth, cv::Mat(), cv::Mat(), target,
                         moved, WarpOptions(), &reused, &a)
                    .ok());
    ASSERT_TRUE(WarpView(source, Rigid3d(), depth, cv::Mat(), cv::Mat(), target,
                         moved, WarpOptions(), &b)
                    .ok());
    EXPECT_TRUE(SameBits(a.depth_m, ref.depth_m)) << target.width;
    EXPECT_TRUE(SameBits(b.depth_m, ref.depth_m)) << target.width;
    EXPECT_TRUE(SameBits(a.source_index, ref.source_index)) << target.width;
  }
}

}  // namespace
}  // namespace rir
