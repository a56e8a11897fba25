#include "plugins/recognition/pipeline/conservative_propagation.h"

#include <algorithm>
#include <array>
#include <boost/heap/d_ary_heap.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <unordered_map>
#include <vector>

#include "engine/vision/camera_model.h"

namespace rir::recognition {
namespace {

constexpr int kLabBins = 16;  // per axis: bins of 16 levels
constexpr int kColorBinCount = kLabBins * kLabBins * kLabBins;

bool Valid(float z) { return z > 0.0f && std::isfinite(z); }

// One instance's distributions over its hard pixels of the view, smoothed
// over neighbouring bins and normalised to shares.
struct Distribution {
  std::vector<float> color = std::vector<float>(kColorBinCount, 0.f);
  std::vector<float> normal = std::vector<float>(kNormalBins, 0.f);
  float color_count = 0, normal_count = 0;
  bool has_box = false;
  bool unmovable = false;
  Eigen::Matrix3d object_from_camera_r;
  Eigen::Vector3d object_from_camera_t, half_m;
};

std::vector<float> SmoothColor(const std::vector<float>& h) {
  std::vector<float> out(h.size(), 0.f);
  for (int l = 0; l < kLabBins; ++l) {
    for (int a = 0; a < kLabBins; ++a) {
      for (int b = 0; b < kLabBins; ++b) {
        const float v = h[(l * kLabBins + a) * kLabBins + b];
        if (v == 0.f) continue;
        for (int dl = std::max(0, l - 1); dl <= std::min(kLabBins - 1, l + 1);
             ++dl) {
          for (int da = std::max(0, a - 1); da <= std::min(kLabBins - 1, a + 1);
               ++da) {
            for (int db = std::max(0, b - 1);
                 db <= std::min(kLabBins - 1, b + 1); ++db) {
              out[(dl * kLabBins + da) * kLabBins + db] += v;
            }
          }
        }
      }
    }
  }
  return out;
}

std::vector<float> SmoothNormal(const std::vector<float>& h) {
  std::vector<float> out(h.size(), 0.f);
  for (int z = 0; z < kNormalBinsZ; ++z) {
    for (int p = 0; p < kNormalBinsPhi; ++p) {
      const float v = h[z * kNormalBinsPhi + p];
      if (v == 0.f) continue;
      for (int dz = std::max(0, z - 1); dz <= std::min(kNormalBinsZ - 1, z + 1);
           ++dz) {
        for (int dp = -1; dp <= 1; ++dp) {  // sectors wrap around
          const int q = (p + dp + kNormalBinsPhi) % kNormalBinsPhi;
          out[dz * kNormalBinsPhi + q] += v;
        }
      }
    }
  }
  return out;
}

struct HeapNode {
  float key;
  int32_t pixel;
  int32_t label;
};
struct KeyLess {
  bool operator()(const HeapNode& a, const HeapNode& b) const {
    return a.key < b.key;  // max-heap
  }
};
using Heap = boost::heap::d_ary_heap<HeapNode, boost::heap::arity<4>,
                                     boost::heap::mutable_<true>,
                                     boost::heap::compare<KeyLess>>;

}  // namespace

Status PropagationOptions::Check() const {
  auto bad = [](const std::string& what) {
    return InvalidArgumentError("Invalid PropagationOptions: " + what);
  };
  if (!(erosion_radius_px >= 0)) return bad("erosion_radius_px < 0");
  if (!(min_color_share >= 0 && min_color_share <= 1)) {
    return bad("min_color_share outside [0, 1]");
  }
  if (!(min_normal_share >= 0 && min_normal_share <= 1)) {
    return bad("min_normal_share outside [0, 1]");
  }
  if (!(box_margin_m >= 0)) return bad("box_margin_m < 0");
  if (!(max_color_step > 0) || !(max_normal_step_deg > 0) ||
      !(max_depth_step > 0)) {
    return bad(
        "max_color_step, max_normal_step_deg, max_depth_step must be > 0");
  }
  if (!(min_similarity >= 0 && min_similarity < 1)) {
    return bad("min_similarity outside [0, 1)");
  }
  return Status::Ok();
}

void PropagationStats::Add(const PropagationStats& o) {
  input_pixels += o.input_pixels;
  hard_pixels += o.hard_pixels;
  thin_pixels += o.thin_pixels;
  speck_pixels += o.speck_pixels;
  grown_pixels += o.grown_pixels;
  output_pixels += o.output_pixels;
}

int ErosionRadiusPx(const PropagationOptions& options, int width_px) {
  return static_cast<int>(
      std::lround(options.erosion_radius_px * width_px / 640.0));
}

StatusOr<cv::Mat> PropagateConservatively(
    const Camera& camera, const Rigid3d& world_from_camera,
    const RgbdImage& image, const cv::Mat& labels, const cv::Mat& free_space,
    const PropagationPriors& priors, const PropagationOptions& o,
    PropagationStats* stats) {
  RIR_RETURN_IF_ERROR(o.Check());
  RIR_RETURN_IF_ERROR(CheckDepthImage(camera, image.depth, "test depth"));
  const cv::Size size(camera.width, camera.height);
  if (image.color.type() != CV_8UC3 || image.color.size() != size ||
      labels.type() != CV_32SC1 || labels.size() != size) {
    return InvalidArgumentError(
        "PropagateConservatively: colour (CV_8UC3) and labels (CV_32SC1) "
        "must be of camera " +
        camera.name + "'s size");
  }
  if (!free_space.empty() &&
      (free_space.type() != CV_8UC1 || free_space.size() != size)) {
    return InvalidArgumentError(
        "PropagateConservatively: free_space must be CV_8UC1 of camera " +
        camera.name + "'s size");
  }
  const std::map<int32_t, PosedBox>& boxes = priors.boxes;
  const int w = size.width, h = size.height, n = w * h;
  // Continuous, for the flat indexing of the growth.
  const cv::Mat depth =
      image.depth.isContinuous() ? image.depth : image.depth.clone();
  RIR_ASSIGN_OR_RETURN(cv::Mat normals, NormalsFromDepth(camera, depth));
  cv::Mat lab;
  cv::cvtColor(image.color, lab, cv::COLOR_BGR2Lab);
  PropagationStats s;

  // 1. Shrink. Boundary pixels: valid, with a valid 4-neighbour of another
  // label (0 included); erosion by the disk keeps a labelled pixel at
  // distance >= r from every boundary pixel.
  const int r = ErosionRadiusPx(o, w);
  cv::Mat out = labels.clone();
  if (r > 0) {
    cv::Mat not_boundary(size, CV_8UC1, cv::Scalar(1));
    for (int v = 0; v < h; ++v) {
      const int32_t* l = labels.ptr<int32_t>(v);
      const float* d = depth.ptr<float>(v);
      uint8_t* nb = not_boundary.ptr<uint8_t>(v);
      for (int u = 0; u < w; ++u) {
        if (!Valid(d[u])) continue;
        auto differs = [&](int uu, int vv) {
          return Valid(depth.at<float>(vv, uu)) &&
                 labels.at<int32_t>(vv, uu) != l[u];
        };
        if ((u > 0 && differs(u - 1, v)) || (u + 1 < w && differs(u + 1, v)) ||
            (v > 0 && differs(u, v - 1)) || (v + 1 < h && differs(u, v + 1))) {
          nb[u] = 0;
        }
      }
    }
    cv::Mat dist_boundary;
    cv::distanceTransform(not_boundary, dist_boundary, cv::DIST_L2,
                          cv::DIST_MASK_5);
    // Eroded (hard interior) pixels, then the distance of every pixel to
    // the nearest one and that one's component. A labelled pixel farther
    // than r from its own instance's interior is outside the opening; it
    // counts as thin only farther than 2r: the opening also cuts a thick
    // mask's corners (r * sqrt(2) from the interior), which are boundary,
    // not thin structure.
    cv::Mat not_interior(size, CV_8UC1, cv::Scalar(1));
    for (int v = 0; v < h; ++v) {
      const int32_t* l = labels.ptr<int32_t>(v);
      const float* db = dist_boundary.ptr<float>(v);
      uint8_t* ni = not_interior.ptr<uint8_t>(v);
      for (int u = 0; u < w; ++u) {
        if (l[u] != 0 && db[u] >= r) ni[u] = 0;
      }
    }
    cv::Mat dist_interior, component;
    cv::Mat thin = cv::Mat::zeros(size, CV_8UC1);
    cv::distanceTransform(not_interior, dist_interior, component, cv::DIST_L2,
                          cv::DIST_MASK_5, cv::DIST_LABEL_CCOMP);
    // Interiors of two instances are >= 2r apart, so a component holds one.
    std::unordered_map<int, int32_t> component_id;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        if (not_interior.at<uint8_t>(v, u) == 0) {
          component_id[component.at<int>(v, u)] = labels.at<int32_t>(v, u);
        }
      }
    }
    for (int v = 0; v < h; ++v) {
      const int32_t* l = labels.ptr<int32_t>(v);
      const uint8_t* ni = not_interior.ptr<uint8_t>(v);
      const float* di = dist_interior.ptr<float>(v);
      const int* cc = component.ptr<int>(v);
      int32_t* o_row = out.ptr<int32_t>(v);
      for (int u = 0; u < w; ++u) {
        if (l[u] == 0) continue;
        ++s.input_pixels;
        if (ni[u] == 0) {
          ++s.hard_pixels;
          continue;
        }
        auto it = component_id.find(cc[u]);
        const bool near_interior =
            di[u] <= 2 * r && it != component_id.end() && it->second == l[u];
        if (near_interior) {
          o_row[u] = 0;  // boundary band of a thick instance: regrown below
        } else {
          thin.ptr<uint8_t>(v)[u] = 1;
        }
      }
    }
    // A thin part is an object's only when it has an object's size: specks
    // of a few pixels (a warp's stray votes on a new object) would seed the
    // growth over it. Components under 2 r^2 pixels (a disk's area) go.
    cv::Mat component_of, component_stats, centroids;
    const int components = cv::connectedComponentsWithStats(
        thin, component_of, component_stats, centroids, 8, CV_32S);
    const int min_thin_px = 2 * r * r;
    for (int v = 0; v < h; ++v) {
      const int* cc = component_of.ptr<int>(v);
      int32_t* o_row = out.ptr<int32_t>(v);
      for (int u = 0; u < w; ++u) {
        if (cc[u] <= 0 || cc[u] >= components) continue;
        if (component_stats.at<int>(cc[u], cv::CC_STAT_AREA) < min_thin_px) {
          o_row[u] = 0;
          ++s.speck_pixels;
        } else {
          ++s.thin_pixels;
        }
      }
    }
  } else {
    s.input_pixels = s.hard_pixels = cv::countNonZero(labels);
  }

  // Per-pixel bins, then each instance's distributions over its hard pixels.
  std::vector<int16_t> color_bin(n), normal_bin(n, -1);
  for (int v = 0; v < h; ++v) {
    const cv::Vec3b* c = lab.ptr<cv::Vec3b>(v);
    const cv::Vec3f* nn = normals.ptr<cv::Vec3f>(v);
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      color_bin[i] = static_cast<int16_t>(
          ((c[u][0] >> 4) * kLabBins + (c[u][1] >> 4)) * kLabBins +
          (c[u][2] >> 4));
      if (std::isfinite(nn[u][0])) {
        normal_bin[i] = static_cast<int16_t>(
            NormalHistogramBin(Eigen::Vector3d(nn[u][0], nn[u][1], nn[u][2])));
      }
    }
  }
  std::unordered_map<int32_t, Distribution> dist;
  for (int i = 0; i < n; ++i) {
    const int32_t id = out.at<int32_t>(i / w, i % w);
    if (id == 0) continue;
    Distribution& d = dist[id];
    d.color[color_bin[i]] += 1.f;
    d.color_count += 1.f;
    if (normal_bin[i] >= 0) {
      d.normal[normal_bin[i]] += 1.f;
      d.normal_count += 1.f;
    }
  }
  for (auto& [id, d] : dist) {
    d.color = SmoothColor(d.color);
    d.normal = SmoothNormal(d.normal);
    d.unmovable = priors.unmovable.count(id) > 0;
    auto b = boxes.find(id);
    if (b != boxes.end()) {
      const Rigid3d object_from_camera =
          b->second.world_from_object.Inverse() * world_from_camera;
      d.has_box = true;
      d.object_from_camera_r = object_from_camera.rotation.toRotationMatrix();
      d.object_from_camera_t = object_from_camera.translation;
      d.half_m =
          b->second.size_m / 2.0 + Eigen::Vector3d::Constant(o.box_margin_m);
    }
  }
  const cv::Mat free_flat = free_space.empty() || free_space.isContinuous()
                                ? free_space
                                : free_space.clone();
  auto possible = [&](int i, int32_t id) {
    const Distribution& d = dist.at(id);
    if (d.unmovable && !free_flat.empty() && free_flat.data[i] != 0) {
      return false;
    }
    if (d.color[color_bin[i]] < o.min_color_share * d.color_count) {
      return false;
    }
    if (normal_bin[i] >= 0 && d.normal_count > 0 &&
        d.normal[normal_bin[i]] < o.min_normal_share * d.normal_count) {
      return false;
    }
    if (d.has_box) {
      const int u = i % w, v = i / w;
      const double z = depth.at<float>(v, u);
      const Eigen::Vector3d p =
          d.object_from_camera_r *
              Eigen::Vector3d(z * (u - camera.cx) / camera.fx,
                              z * (v - camera.cy) / camera.fy, z) +
          d.object_from_camera_t;
      if (!(p.cwiseAbs().array() <= d.half_m.array()).all()) return false;
    }
    return true;
  };
  // Similarity of pixel q to its labelled neighbour p (1 = identical).
  auto similarity = [&](int q, int p) {
    const cv::Vec3b a = image.color.at<cv::Vec3b>(q / w, q % w);
    const cv::Vec3b b = image.color.at<cv::Vec3b>(p / w, p % w);
    const double color_step = (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) +
                               std::abs(a[2] - b[2])) /
                              3.0;
    const double zq = depth.at<float>(q / w, q % w);
    const double zp = depth.at<float>(p / w, p % w);
    const double depth_step = std::abs(zq - zp) / std::min(zq, zp);
    double key = std::min(1.0 - color_step / o.max_color_step,
                          1.0 - depth_step / o.max_depth_step);
    const cv::Vec3f nq = normals.at<cv::Vec3f>(q / w, q % w);
    const cv::Vec3f np = normals.at<cv::Vec3f>(p / w, p % w);
    if (std::isfinite(nq[0]) && std::isfinite(np[0])) {
      const double c = std::clamp(static_cast<double>(nq.dot(np)), -1.0, 1.0);
      const double angle_deg = std::acos(c) * 180.0 / M_PI;
      key = std::min(key, 1.0 - angle_deg / o.max_normal_step_deg);
    }
    return static_cast<float>(key);
  };

  // 3. Grow from the hard labels.
  Heap heap;
  std::vector<Heap::handle_type> handle(n);
  std::vector<uint8_t> in_heap(n, 0);
  int32_t* lab_out = out.ptr<int32_t>(0);  // continuous (clone)
  const float* z = depth.ptr<float>(0);
  auto offer = [&](int q, int p) {
    if (lab_out[q] != 0 || !Valid(z[q])) return;
    const int32_t id = lab_out[p];
    const float key = similarity(q, p);
    if (!(key >= o.min_similarity)) return;
    if (in_heap[q] && (*handle[q]).key >= key) return;
    if (!possible(q, id)) return;
    if (in_heap[q]) {
      heap.increase(handle[q], HeapNode{key, q, id});
    } else {
      handle[q] = heap.push(HeapNode{key, q, id});
      in_heap[q] = 1;
    }
  };
  auto offer_neighbours = [&](int p) {
    const int u = p % w, v = p / w;
    if (u > 0) offer(p - 1, p);
    if (u + 1 < w) offer(p + 1, p);
    if (v > 0) offer(p - w, p);
    if (v + 1 < h) offer(p + w, p);
  };
  for (int p = 0; p < n; ++p) {
    if (lab_out[p] != 0) offer_neighbours(p);
  }
  while (!heap.empty()) {
    const HeapNode top = heap.top();
    if (top.key < o.min_similarity) break;
    heap.pop();
    in_heap[top.pixel] = 0;
    lab_out[top.pixel] = top.label;
    ++s.grown_pixels;
    offer_neighbours(top.pixel);
  }
  s.output_pixels = cv::countNonZero(out);
  if (stats != nullptr) stats->Add(s);
  return out;
}

}  // namespace rir::recognition
