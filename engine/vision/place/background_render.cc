#include "engine/vision/place/background_render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace rir {

struct BackgroundRenderer::Impl {
  const BackgroundModel* model = nullptr;
  BackgroundRenderOptions options;
  float resolution = 0;
  // Leaf centres, block by block (structure of arrays).
  std::vector<float> x, y, z;     // surface points
  std::vector<float> nx, ny, nz;  // normals (zero: none)
  std::vector<float> ox, oy, oz;  // voxel centres
  // What a pixel shows, per leaf in the same order and per face (front:
  // the side the normal points to): the output pass reads these (14
  // bytes a leaf, ordered by block like the pixels' leaves) instead of the
  // model's leaves scattered over megabytes.
  std::vector<cv::Vec3b> color, color_behind;
  std::vector<int32_t> instance, instance_behind;
  struct Block {
    Eigen::Vector3f center;
    float radius;
    uint32_t begin, end;
  };
  std::vector<Block> blocks;
};

BackgroundRenderer::BackgroundRenderer(const BackgroundModel& model,
                                       BackgroundRenderOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.model = &model;
  r.options = options;
  r.resolution = static_cast<float>(model.resolution_m());
  // Blocks of 16^3 voxels: key >> 4 per axis.
  std::map<uint64_t, std::vector<uint32_t>> by_block;
  const std::vector<BackgroundLeaf>& leaves = model.leaves();
  for (uint32_t i = 0; i < leaves.size(); ++i) {
    const uint16_t* k = leaves[i].key;
    by_block[(uint64_t{k[0]} >> 4) | ((uint64_t{k[1]} >> 4) << 12) |
             ((uint64_t{k[2]} >> 4) << 24)]
        .push_back(i);
  }
  r.x.reserve(leaves.size());
  r.y.reserve(leaves.size());
  r.z.reserve(leaves.size());
  r.color.reserve(leaves.size());
  r.instance.reserve(leaves.size());
  r.color_behind.reserve(leaves.size());
  r.instance_behind.reserve(leaves.size());
  for (const auto& [id, members] : by_block) {
    Impl::Block b;
    b.begin = static_cast<uint32_t>(r.x.size());
    Eigen::Vector3f lo = leaves[members[0]].surface_m, hi = lo;
    for (uint32_t i : members) {
      const Eigen::Vector3f& c = leaves[i].center_m;
      const Eigen::Vector3f& s = leaves[i].surface_m;
      r.x.push_back(s.x());
      r.y.push_back(s.y());
      r.z.push_back(s.z());
      r.nx.push_back(leaves[i].normal.x());
      r.ny.push_back(leaves[i].normal.y());
      r.nz.push_back(leaves[i].normal.z());
      r.ox.push_back(c.x());
      r.oy.push_back(c.y());
      r.oz.push_back(c.z());
      r.color.push_back(leaves[i].color_bgr);
      r.instance.push_back(leaves[i].instance);
      r.color_behind.push_back(leaves[i].color_behind_bgr);
      r.instance_behind.push_back(leaves[i].instance_behind);
      lo = lo.cwiseMin(s);
      hi = hi.cwiseMax(s);
    }
    b.end = static_cast<uint32_t>(r.x.size());
    b.center = (lo + hi) / 2;
    // Surface points lie within their voxel: half a diagonal from a centre.
    b.radius = (hi - lo).norm() / 2 + r.resolution;
    r.blocks.push_back(b);
  }
}

BackgroundRenderer::~BackgroundRenderer() = default;
BackgroundRenderer::BackgroundRenderer(BackgroundRenderer&&) noexcept = default;
int64_t BackgroundRenderer::blocks() const {
  return static_cast<int64_t>(impl_->blocks.size());
}
const BackgroundModel& BackgroundRenderer::model() const {
  return *impl_->model;
}

namespace {

void Allocate(const Camera& camera, BackgroundRender* out) {
  const cv::Size size(camera.width, camera.height);
  out->depth.create(size, CV_32FC1);
  out->color.create(size, CV_8UC3);
  out->instance.create(size, CV_32SC1);
}

// Whether a block's leaves can change nothing: every pixel its splats
// could reach (the screen rectangle of its bounding sphere, grown by the
// largest splat) already holds an in-voxel hit nearer than any of its
// voxels (the leaf test of Render, for a whole block at once: blocks are
// drawn nearest first, so the rooms behind a wall end here). A block
// reaching the near plane, or whose rectangle exceeds kMaxBlockTestPx, is
// never hidden.
constexpr int kMaxBlockTestPx = 64 * 64;

// Whether every pixel of the rectangle [u0, u1] x [v0, v1] (within the
// image) already holds an in-voxel hit no farther than `zmin`: then
// nothing drawn there from `zmin` on changes a pixel. One pass of compares
// per row, without data-dependent branches.
bool CoveredNearer(const std::vector<float>& zbuf, int w, int u0, int u1,
                   int v0, int v1, float zmin) {
  if (u0 > u1 || v0 > v1) return false;
  for (int v = v0; v <= v1; ++v) {
    const float* row = zbuf.data() + static_cast<size_t>(v) * w;
    bool covered = true;
    for (int u = u0; u <= u1; ++u) covered &= row[u] <= zmin;
    if (!covered) return false;
  }
  return true;
}

bool BlockHidden(const Eigen::Vector3f& center_w, float radius,
                 const Eigen::Matrix3f& R, const Eigen::Vector3f& t, float fx,
                 float fy, float cx, float cy, int w, int h, float near_z,
                 float half_edge, float resolution, float inside,
                 const std::vector<float>& zbuf) {
  const Eigen::Vector3f c = R * center_w + t;
  const float z0 = c.z() - radius, z1 = c.z() + radius;
  if (z0 <= near_z) return false;
  // x / z over the sphere lies within these (the nearest depth for the
  // side away from the axis, the farthest for the side across it).
  const auto bounds = [&](float a, float* lo, float* hi) {
    *lo = (a - radius) / (a - radius < 0 ? z0 : z1);
    *hi = (a + radius) / (a + radius > 0 ? z0 : z1);
  };
  float xlo, xhi, ylo, yhi;
  bounds(c.x(), &xlo, &xhi);
  bounds(c.y(), &ylo, &yhi);
  const float pad_u = fx * half_edge / z0 + 1, pad_v = fy * half_edge / z0 + 1;
  const int u0 =
      std::max(0, static_cast<int>(std::floor(fx * xlo + cx - pad_u)));
  const int u1 =
      std::min(w - 1, static_cast<int>(std::ceil(fx * xhi + cx + pad_u)));
  const int v0 =
      std::max(0, static_cast<int>(std::floor(fy * ylo + cy - pad_v)));
  const int v1 =
      std::min(h - 1, static_cast<int>(std::ceil(fy * yhi + cy + pad_v)));
  // A block covering much of the view is near and rarely hidden; its test
  // would cost a pass over much of the z-buffer.
  if (u0 > u1 || v0 > v1 || (u1 - u0 + 1) * (v1 - v0 + 1) > kMaxBlockTestPx) {
    return false;
  }
  // No in-voxel hit of the block is nearer than this along the optical
  // axis: a hit lies within sqrt(3) * inside of its voxel's centre, the
  // centre within radius - resolution + sqrt(3) / 2 * resolution of the
  // block's (the radius covers the surface points plus an edge), and
  // 0.73 + 1.73 m <= 1 + 2 m for the margin m = inside / resolution - 1/2.
  const float zmin = z0 - resolution - 2 * (inside - 0.5f * resolution);
  return CoveredNearer(zbuf, w, u0, u1, v0, v1, zmin);
}

}  // namespace

void BackgroundRenderer::Render(const Camera& camera,
                                const Rigid3d& world_from_camera,
                                BackgroundRender* out) const {
  const Impl& r = *impl_;
  Allocate(camera, out);
  const int w = camera.width, h = camera.height;
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  const Eigen::Matrix3f R =
      camera_from_world.rotation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = camera_from_world.translation.cast<float>();
  const float fx = static_cast<float>(camera.fx);
  const float fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx);
  const float cy = static_cast<float>(camera.cy);
  const float near_z = static_cast<float>(r.options.near_m);
  const float far_z = static_cast<float>(r.options.far_m);
  const float half_edge =
      0.5f * static_cast<float>(r.options.splat_scale) * r.resolution;
  // Side planes of the frustum through the camera centre (inward normals):
  // pixel column -0.5 .. w - 0.5, row -0.5 .. h - 0.5.
  const Eigen::Vector3f planes[4] = {
      Eigen::Vector3f(fx, 0, cx + 0.5f).normalized(),
      Eigen::Vector3f(-fx, 0, w - 0.5f - cx).normalized(),
      Eigen::Vector3f(0, fy, cy + 0.5f).normalized(),
      Eigen::Vector3f(0, -fy, h - 0.5f - cy).normalized()};
  // Two z-buffers: `zbuf` takes the hits of rays that meet a leaf's plane
  // inside the leaf's voxel (the ray passes through that patch of
  // surface); `fbuf` takes the rest of each leaf's splat (the plane
  // extended beyond its voxel, depth kept within an edge of the surface
  // point), and fills only pixels that no in-voxel hit reaches. Without
  // the split a splat drawn past its voxel at a silhouette hides the
  // farther surface that the pixel's ray does reach.
  const bool clip = r.options.clip_to_voxel;
  // Each pixel shows the face of its leaf the camera is on (a wall between
  // two rooms shows each room its own face).
  const bool two_faces = r.options.two_faces;
  const float inside =
      0.5f * r.resolution *
      (1.0f + 2.0f * static_cast<float>(r.options.clip_margin));
  const size_t n_px = static_cast<size_t>(w) * h;
  // Per-thread buffers, reused from view to view: a fresh megabyte each
  // view costs its page faults, more than a small model's drawing.
  static thread_local std::vector<float> zbuf, fbuf;
  static thread_local std::vector<int32_t> ibuf, jbuf;
  zbuf.assign(n_px, std::numeric_limits<float>::infinity());
  ibuf.assign(n_px, -1);
  fbuf.assign(clip ? n_px : 0, std::numeric_limits<float>::infinity());
  jbuf.assign(clip ? n_px : 0, -1);
  // C_k . ray = P1[k] xx + P0[k][yy] for world axis k in camera axes.
  float P1[3];
  std::vector<float> P0[3];
  for (int k = 0; k < 3; ++k) {
    P1[k] = R(0, k) / fx;
    P0[k].resize(clip ? h : 0);
    for (int yy = 0; yy < static_cast<int>(P0[k].size()); ++yy) {
      P0[k][yy] = -R(0, k) * cx / fx + R(1, k) * (yy - cy) / fy + R(2, k);
    }
  }
  // Visible blocks, nearest first: most pixels then find their in-voxel
  // hit early and later leaves fail the depth test before the voxel test.
  std::vector<std::pair<float, uint32_t>> visible;
  visible.reserve(r.blocks.size());
  for (uint32_t bi = 0; bi < r.blocks.size(); ++bi) {
    const Impl::Block& b = r.blocks[bi];
    const Eigen::Vector3f c = R * b.center + t;
    if (c.z() + b.radius < near_z || c.z() - b.radius > far_z) continue;
    bool outside = false;
    for (const Eigen::Vector3f& n : planes) {
      if (n.dot(c) < -b.radius) outside = true;
    }
    if (outside) continue;
    visible.emplace_back(c.norm() - b.radius, bi);
  }
  std::sort(visible.begin(), visible.end());
  for (const auto& [block_near, bi] : visible) {
    const Impl::Block& b = r.blocks[bi];
    if (clip && BlockHidden(b.center, b.radius, R, t, fx, fy, cx, cy, w, h,
                            near_z, half_edge, r.resolution, inside, zbuf)) {
      continue;
    }
    for (uint32_t i = b.begin; i < b.end; ++i) {
      const float pz =
          R(2, 0) * r.x[i] + R(2, 1) * r.y[i] + R(2, 2) * r.z[i] + t.z();
      if (pz < near_z || pz > far_z) continue;
      const float px =
          R(0, 0) * r.x[i] + R(0, 1) * r.y[i] + R(0, 2) * r.z[i] + t.x();
      const float py =
          R(1, 0) * r.x[i] + R(1, 1) * r.y[i] + R(1, 2) * r.z[i] + t.y();
      const float inv_z = 1.0f / pz;
      const float u = fx * px * inv_z + cx;
      const float v = fy * py * inv_z + cy;
      const float hu = fx * half_edge * inv_z;
      const float hv = fy * half_edge * inv_z;
      // Depth along pixel (xx, yy)'s ray where it meets the leaf's plane:
      // (n.p) / (n.ray), ray = ((xx - cx) / fx, (yy - cy) / fy, 1), whose
      // denominator is linear in xx and yy.
      const float qx =
          R(0, 0) * r.nx[i] + R(0, 1) * r.ny[i] + R(0, 2) * r.nz[i];
      const float qy =
          R(1, 0) * r.nx[i] + R(1, 1) * r.ny[i] + R(1, 2) * r.nz[i];
      const float qz =
          R(2, 0) * r.nx[i] + R(2, 1) * r.ny[i] + R(2, 2) * r.nz[i];
      const bool planar = qx != 0 || qy != 0 || qz != 0;
      const float num = qx * px + qy * py + qz * pz;
      // The buffers hold 2 * leaf + face: 1 when the camera (the origin
      // here) is behind the leaf's plane, n . (0 - p) < 0.
      const int32_t tag =
          static_cast<int32_t>(2 * i) + (two_faces && num > 0 ? 1 : 0);
      const float da = qx / fx, db = qy / fy;
      const float dc = qz - qx * cx / fx - qy * cy / fy;
      const float zlo = pz - r.resolution, zhi = pz + r.resolution;
      const int ur = static_cast<int>(std::lround(u));
      const int vr = static_cast<int>(std::lround(v));
      // The splat square (at least the pixel of the surface point).
      const int sx0 = std::min(ur, static_cast<int>(std::ceil(u - hu)));
      const int sx1 = std::max(ur, static_cast<int>(std::floor(u + hu)));
      const int sy0 = std::min(vr, static_cast<int>(std::ceil(v - hv)));
      const int sy1 = std::max(vr, static_cast<int>(std::floor(v + hv)));
      if (!clip || !planar) {
        const int x0 = std::max(0, sx0), x1 = std::min(w - 1, sx1);
        const int y0 = std::max(0, sy0), y1 = std::min(h - 1, sy1);
        for (int yy = y0; yy <= y1; ++yy) {
          float* zrow = zbuf.data() + static_cast<size_t>(yy) * w;
          int32_t* irow = ibuf.data() + static_cast<size_t>(yy) * w;
          for (int xx = x0; xx <= x1; ++xx) {
            float z = pz;
            if (planar) {
              const float den = da * xx + db * yy + dc;
              z = std::abs(den) > 1e-6f ? std::clamp(num / den, zlo, zhi) : pz;
            }
            if (z < zrow[xx]) {
              zrow[xx] = z;
              irow[xx] = tag;
            }
          }
        }
        continue;
      }
      // Voxel centre in the camera frame.
      const float vx =
          R(0, 0) * r.ox[i] + R(0, 1) * r.oy[i] + R(0, 2) * r.oz[i] + t.x();
      const float vy =
          R(1, 0) * r.ox[i] + R(1, 1) * r.oy[i] + R(1, 2) * r.oz[i] + t.y();
      const float vz =
          R(2, 0) * r.ox[i] + R(2, 1) * r.oy[i] + R(2, 2) * r.oz[i] + t.z();
      // The hit of pixel (xx, yy), z = num / den, has voxel coordinate k
      // (world axis k = column k of R) L_k = z (C_k . ray) - C_k . v, with
      // C_k . ray = P1[k] xx + P0[k][yy]: three multiply-adds per pixel.
      float Bk[3];
      for (int k = 0; k < 3; ++k) {
        Bk[k] = R(0, k) * vx + R(1, k) * vy + R(2, k) * vz;
      }
      // The splat square only (the voxel's footprint reaches past it on
      // oblique surfaces; the neighbouring leaves' squares cover that).
      const int x0 = std::max(0, sx0), x1 = std::min(w - 1, sx1);
      const int y0 = std::max(0, sy0), y1 = std::min(h - 1, sy1);
      // A leaf hidden behind in-voxel hits over its whole square changes
      // nothing: none of its in-voxel hits is nearer than `zmin` (the
      // grown voxel's extent along the optical axis), and the fill buffer
      // of a pixel with an in-voxel hit is not read. Blocks are drawn
      // nearest first, so leaves behind a wall end here, after a pass of
      // compares without divisions or data-dependent branches.
      const float zmin = vz - inside * (std::abs(R(2, 0)) + std::abs(R(2, 1)) +
                                        std::abs(R(2, 2)));
      const bool hidden = CoveredNearer(zbuf, w, x0, x1, y0, y1, zmin);
      if (hidden) continue;
      for (int yy = y0; yy <= y1; ++yy) {
        const size_t row = static_cast<size_t>(yy) * w;
        const float p00 = P0[0][yy], p01 = P0[1][yy], p02 = P0[2][yy];
        for (int xx = x0; xx <= x1; ++xx) {
          const float den = da * xx + db * yy + dc;
          if (!(std::abs(den) > 1e-6f)) continue;
          const float z = num / den;
          // A pixel with an in-voxel hit nearer needs neither test.
          if (!(z < zbuf[row + xx])) continue;
          const float fxx = static_cast<float>(xx);
          const bool hit =
              (z > 0) & (std::abs(z * (P1[0] * fxx + p00) - Bk[0]) <= inside) &
              (std::abs(z * (P1[1] * fxx + p01) - Bk[1]) <= inside) &
              (std::abs(z * (P1[2] * fxx + p02) - Bk[2]) <= inside);
          if (hit) {
            zbuf[row + xx] = z;
            ibuf[row + xx] = tag;
          } else {
            const float zc = std::clamp(z, zlo, zhi);
            if (zc < fbuf[row + xx]) {
              fbuf[row + xx] = zc;
              jbuf[row + xx] = tag;
            }
          }
        }
      }
    }
  }
  if (clip && r.options.fill_outside_voxel) {
    for (size_t p = 0; p < n_px; ++p) {
      if (ibuf[p] < 0 && jbuf[p] >= 0) {
        zbuf[p] = fbuf[p];
        ibuf[p] = jbuf[p];
      }
    }
  }
  for (int yy = 0; yy < h; ++yy) {
    float* d = out->depth.ptr<float>(yy);
    cv::Vec3b* col = out->color.ptr<cv::Vec3b>(yy);
    int32_t* ins = out->instance.ptr<int32_t>(yy);
    const size_t row = static_cast<size_t>(yy) * w;
    for (int xx = 0; xx < w; ++xx) {
      const int32_t tag = ibuf[row + xx];
      if (tag < 0) {
        d[xx] = 0;
        col[xx] = cv::Vec3b(0, 0, 0);
        ins[xx] = 0;
        continue;
      }
      d[xx] = zbuf[row + xx];
      const int32_t i = tag >> 1;
      const bool behind = tag & 1;
      col[xx] = behind ? r.color_behind[i] : r.color[i];
      ins[xx] = behind ? r.instance_behind[i] : r.instance[i];
    }
  }
}

void RenderBackgroundByRayCast(const BackgroundModel& model,
                               const Camera& camera,
                               const Rigid3d& world_from_camera,
                               double max_range_m, BackgroundRender* out) {
  Allocate(camera, out);
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d o = world_from_camera.translation;
  for (int v = 0; v < camera.height; ++v) {
    float* d = out->depth.ptr<float>(v);
    cv::Vec3b* col = out->color.ptr<cv::Vec3b>(v);
    int32_t* ins = out->instance.ptr<int32_t>(v);
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d dir =
          R * Eigen::Vector3d((u - camera.cx) / camera.fx,
                              (v - camera.cy) / camera.fy, 1.0);
      Eigen::Vector3d hit;
      d[u] = 0;
      col[u] = cv::Vec3b(0, 0, 0);
      ins[u] = 0;
      if (!model.CastRay(o, dir, max_range_m, &hit)) continue;
      d[u] = static_cast<float>((R.transpose() * (hit - o)).z());
      if (const BackgroundLeaf* leaf = model.FindLeaf(hit)) {
        const bool front = leaf->FrontFacing(o.cast<float>());
        col[u] = front ? leaf->color_bgr : leaf->color_behind_bgr;
        ins[u] = front ? leaf->instance : leaf->instance_behind;
      }
    }
  }
}

}  // namespace rir
