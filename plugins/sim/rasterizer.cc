#include "plugins/sim/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rir::sim {
namespace {

using Eigen::Vector3f;

constexpr float kNearM = 0.02f;

// A triangle that survived culling, in camera coordinates.
struct CamTri {
  Vector3f n;             // unit normal
  float d;                // plane: n · p = d
  Vector3f tex_u, tex_v;  // texture axes; u_m = p · tex_u - u0
  float u0, v0;
  const Material* material;
  int32_t instance;
  int32_t category;
};

struct Buffers {
  int w, h;
  std::vector<float> inv_z;  // 1/z of the nearest surface, 0 = none
  std::vector<int32_t> tri;  // index into the CamTri list, -1 = none
};

// Per-thread scratch, so a render allocates nothing once warmed up.
struct Scratch {
  Buffers buf{0, 0, {}, {}};
  std::vector<CamTri> tris;
  std::vector<float> xn;  // (x - cx) / fx per column
};

struct Intrinsics {
  float fx, fy, cx, cy;
};

// Scan-converts one convex polygon (already in front of the near plane).
void RasterPolygon(const Vector3f* pts, int n, const CamTri& t, int32_t index,
                   const Intrinsics& k, Buffers* b) {
  float u[6], v[6];
  for (int i = 0; i < n; ++i) {
    u[i] = k.fx * pts[i].x() / pts[i].z() + k.cx;
    v[i] = k.fy * pts[i].y() / pts[i].z() + k.cy;
  }
  // 1/z over the image from the plane: 1/z = n·(xn, yn, 1) / d.
  const float a = t.n.x() / (k.fx * t.d), bb = t.n.y() / (k.fy * t.d);
  const float c =
      (t.n.z() - t.n.x() * k.cx / k.fx - t.n.y() * k.cy / k.fy) / t.d;
  for (int f = 1; f + 1 < n; ++f) {
    const float x0 = u[0], y0 = v[0], x1 = u[f], y1 = v[f], x2 = u[f + 1],
                y2 = v[f + 1];
    float area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if (std::abs(area) < 1e-9f) continue;
    const float sign = area > 0 ? 1.0f : -1.0f;
    const int minx =
        std::max(0, static_cast<int>(std::ceil(std::min({x0, x1, x2}))));
    const int maxx = std::min(
        b->w - 1, static_cast<int>(std::floor(std::max({x0, x1, x2}))));
    const int miny =
        std::max(0, static_cast<int>(std::ceil(std::min({y0, y1, y2}))));
    const int maxy = std::min(
        b->h - 1, static_cast<int>(std::floor(std::max({y0, y1, y2}))));
    if (minx > maxx || miny > maxy) continue;
    // Edge functions e_i(x, y) = A_i x + B_i y + C_i, >= 0 inside.
    const float ax[3] = {x0, x1, x2}, ay[3] = {y0, y1, y2};
    float A[3], B[3], C[3];
    for (int e = 0; e < 3; ++e) {
      const int i = e, j = (e + 1) % 3;
      A[e] = sign * (ay[i] - ay[j]);
      B[e] = sign * (ax[j] - ax[i]);
      C[e] = sign * (ax[i] * ay[j] - ax[j] * ay[i]);
    }
    for (int y = miny; y <= maxy; ++y) {
      // The row's span where all edge functions are >= 0, widened by a
      // pixel against rounding; the exact tests below decide each pixel,
      // so this only skips pixels of the bounding box that cannot pass.
      float lo = static_cast<float>(minx), hi = static_cast<float>(maxx);
      bool empty = false;
      for (int e = 0; e < 3; ++e) {
        const float rest = B[e] * y + C[e];
        if (A[e] > 0) {
          lo = std::max(lo, -rest / A[e] - 1.0f);
        } else if (A[e] < 0) {
          hi = std::min(hi, -rest / A[e] + 1.0f);
        } else if (rest < 0) {
          empty = true;
        }
      }
      if (empty || lo > hi) continue;
      const int xs = std::max(minx, static_cast<int>(std::floor(lo)));
      const int xe = std::min(maxx, static_cast<int>(std::ceil(hi)));
      float e0 = A[0] * xs + B[0] * y + C[0];
      float e1 = A[1] * xs + B[1] * y + C[1];
      float e2 = A[2] * xs + B[2] * y + C[2];
      float iz = a * xs + bb * y + c;
      const int row = y * b->w;
      for (int x = xs; x <= xe; ++x) {
        if (e0 >= 0 && e1 >= 0 && e2 >= 0 && iz > b->inv_z[row + x]) {
          b->inv_z[row + x] = iz;
          b->tri[row + x] = index;
        }
        e0 += A[0];
        e1 += A[1];
        e2 += A[2];
        iz += a;
      }
    }
  }
}

// Clips a triangle against z >= kNearM (Sutherland-Hodgman, one plane).
int ClipNear(const Vector3f in[3], Vector3f out[4]) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Vector3f& p = in[i];
    const Vector3f& q = in[(i + 1) % 3];
    const bool pin = p.z() >= kNearM, qin = q.z() >= kNearM;
    if (pin) out[n++] = p;
    if (pin != qin) {
      const float s = (kNearM - p.z()) / (q.z() - p.z());
      out[n++] = p + (q - p) * s;
    }
  }
  return n;
}

}  // namespace

void Render(const Scene& scene, const Camera& camera,
            const Rigid3d& world_from_camera, const Lighting& lighting,
            RenderOutput* out) {
  const int w = camera.width, h = camera.height;
  const Intrinsics k{
      static_cast<float>(camera.fx), static_cast<float>(camera.fy),
      static_cast<float>(camera.cx), static_cast<float>(camera.cy)};
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  const Eigen::Matrix3f R =
      camera_from_world.rotation.toRotationMatrix().cast<float>();
  const Vector3f T = camera_from_world.translation.cast<float>();
  const Vector3f cam_pos = world_from_camera.translation.cast<float>();
  // Half field of view cone (plus margin) for culling whole instances.
  const float tan_half = std::hypot(w / (2 * k.fx), h / (2 * k.fy));
  const float cos_cone = 1.0f / std::sqrt(1 + tan_half * tan_half);
  const float sin_cone = std::sqrt(1 - cos_cone * cos_cone);

  thread_local Scratch scratch;
  Buffers& buf = scratch.buf;
  buf.w = w;
  buf.h = h;
  buf.inv_z.assign(static_cast<size_t>(w) * h, 0.0f);
  buf.tri.assign(static_cast<size_t>(w) * h, -1);
  std::vector<CamTri>& tris = scratch.tris;
  tris.clear();
  for (const InstanceRange& r : scene.ranges) {
    const Vector3f c = R * r.center + T;
    // Outside the view cone and not containing the camera: skip.
    const float dist = c.norm();
    if (dist > r.radius) {
      const float along = c.z() / dist;
      const float angle_sin = r.radius / dist;
      const float cos_limit = cos_cone * std::sqrt(1 - angle_sin * angle_sin) -
                              sin_cone * angle_sin;
      if (along < cos_limit) continue;
    }
    for (int i = r.first; i < r.first + r.count; ++i) {
      const Triangle& t = scene.triangles[i];
      // Back faces: the camera is behind the plane.
      if (t.normal.dot(cam_pos - t.v[0]) <= 0) continue;
      const Vector3f v[3] = {R * t.v[0] + T, R * t.v[1] + T, R * t.v[2] + T};
      if (v[0].z() < kNearM && v[1].z() < kNearM && v[2].z() < kNearM) continue;
      Vector3f poly[4];
      const int n = ClipNear(v, poly);
      if (n < 3) continue;
      CamTri ct;
      ct.n = R * t.normal;
      ct.d = ct.n.dot(v[0]);
      const Vector3f tex_o = R * t.tex_origin + T;
      ct.tex_u = R * t.tex_u;
      ct.tex_v = R * t.tex_v;
      ct.u0 = tex_o.dot(ct.tex_u);
      ct.v0 = tex_o.dot(ct.tex_v);
      ct.material = &scene.materials[t.material];
      ct.instance = t.instance_id;
      ct.category =
          t.instance_id >= 0 &&
                  t.instance_id < static_cast<int32_t>(scene.category.size())
              ? scene.category[t.instance_id]
              : 0;
      tris.push_back(ct);
      RasterPolygon(poly, n, ct, static_cast<int32_t>(tris.size() - 1), k,
                    &buf);
    }
  }

  // The nearest lights, in camera coordinates.
  std::vector<std::pair<float, SceneLight>> lights;
  for (const SceneLight& l : scene.lights) {
    lights.push_back({(l.position_m - cam_pos).squaredNorm(),
                      SceneLight{R * l.position_m + T, l.intensity,
                                 l.color_bgr}});
  }
  std::sort(lights.begin(), lights.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (static_cast<int>(lights.size()) > lighting.max_lights)
    lights.resize(lighting.max_lights);

  out->color.create(h, w, CV_8UC3);
  out->depth.create(h, w, CV_32FC1);
  out->instance.create(h, w, CV_32SC1);
  out->category.create(h, w, CV_32SC1);
  out->incidence.create(h, w, CV_32FC1);
  out->dropout.create(h, w, CV_32FC1);
  std::vector<float>& xn = scratch.xn;
  xn.resize(w);
  for (int x = 0; x < w; ++x) xn[x] = (x - k.cx) / k.fx;
  const cv::Vec3f tint = lighting.tint_bgr * lighting.gain * 255.0f;
  const float inv_fx = 1.0f / k.fx;
  for (int y = 0; y < h; ++y) {
    auto* color = out->color.ptr<cv::Vec3b>(y);
    auto* depth = out->depth.ptr<float>(y);
    auto* inst = out->instance.ptr<int32_t>(y);
    auto* cat = out->category.ptr<int32_t>(y);
    auto* inc = out->incidence.ptr<float>(y);
    auto* drop = out->dropout.ptr<float>(y);
    const int32_t* tri_row = &buf.tri[static_cast<size_t>(y) * w];
    const float yn = (y - k.cy) / k.fy;
    for (int x = 0; x < w; ++x) {
      const int32_t ti = tri_row[x];
      if (ti < 0) {
        color[x] = cv::Vec3b(0, 0, 0);
        depth[x] = 0;
        inst[x] = cat[x] = 0;
        inc[x] = drop[x] = 0;
        continue;
      }
      const CamTri& t = tris[ti];
      const Vector3f ray(xn[x], yn, 1.0f);
      const float n_ray = t.n.dot(ray);
      const float z = t.d / n_ray;
      const Vector3f p = ray * z;
      const float ray_len = std::sqrt(xn[x] * xn[x] + yn * yn + 1.0f);
      const float cos_in = std::abs(n_ray) / ray_len;
      const Material& m = *t.material;
      const float footprint = z * ray_len * inv_fx / std::max(cos_in, 0.15f);
      const cv::Vec3f albedo =
          m.Sample(p.dot(t.tex_u) - t.u0, p.dot(t.tex_v) - t.v0, footprint);
      Vector3f diffuse = Vector3f::Constant(lighting.ambient);
      Vector3f spec = Vector3f::Zero();
      const Vector3f view = p * (-1.0f / (z * ray_len));  // unit, to the eye
      for (const auto& [d2, l] : lights) {
        Vector3f to_light = l.position_m - p;
        const float dist2 = to_light.squaredNorm();
        to_light *= 1.0f / std::sqrt(dist2);
        const float ndl = t.n.dot(to_light);
        if (ndl <= 0) continue;
        // Soft inverse-square falloff: indoor lights are extended sources.
        const float falloff = l.intensity / (1.0f + 0.12f * dist2);
        diffuse += (0.9f * ndl * falloff) * l.color_bgr;
        if (m.specular > 0) {
          // Blinn: (n·h / |h|)^16 from the squared cosine, without a sqrt.
          const Vector3f half = to_light + view;
          const float nh = t.n.dot(half);
          if (nh > 0) {
            const float c2 = nh * nh / half.squaredNorm();
            const float c4 = c2 * c2, c8 = c4 * c4;
            spec += (m.specular * falloff * c8 * c8 * 0.6f) * l.color_bgr;
          }
        }
      }
      cv::Vec3b& c = color[x];
      for (int ch = 0; ch < 3; ++ch) {
        c[ch] = cv::saturate_cast<uint8_t>(
            (albedo[ch] * diffuse[ch] + spec[ch]) * tint[ch]);
      }
      depth[x] = z;
      inst[x] = t.instance;
      cat[x] = t.category;
      inc[x] = cos_in;
      const float lum =
          0.114f * albedo[0] + 0.587f * albedo[1] + 0.299f * albedo[2];
      // Dark surfaces return too little infrared for the pattern matcher.
      drop[x] =
          std::min(1.0f, m.depth_dropout + std::max(0.0f, 0.12f - lum) * 4.0f);
    }
  }
}

}  // namespace rir::sim
