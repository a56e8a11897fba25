#include "engine/vision/place/object_library.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "engine/vision/geometry/voxel_grid.h"

namespace rir {

std::vector<Eigen::Vector3d> ObjectBox::CornersWorld() const {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1 ? 0.5 : -0.5) * size_m.x(),
                                (i & 2 ? 0.5 : -0.5) * size_m.y(),
                                (i & 4 ? 0.5 : -0.5) * size_m.z());
    corners.push_back(world_from_object * local);
  }
  return corners;
}

const ObjectModel* ObjectLibrary::Find(int32_t id) const {
  for (const ObjectModel& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

ObjectLibrarySummary Summarize(const ObjectLibrary& library) {
  ObjectLibrarySummary s;
  s.made_by = library.made_by;
  s.objects = static_cast<int>(library.objects.size());
  for (const ObjectModel& o : library.objects) {
    s.clusters += static_cast<int>(o.clusters.size());
    for (const ObjectCluster& c : o.clusters) s.points += c.num_points();
    s.look_alike_pairs += static_cast<int>(o.look_alikes.size());
  }
  s.look_alike_pairs /= 2;
  return s;
}

Status ObjectLibraryOptions::Check() const {
  RIR_RETURN_IF_ERROR(clustering.Check());
  RIR_RETURN_IF_ERROR(sift.Check());
  auto bad = [](const std::string& what) {
    return InvalidArgumentError("Invalid ObjectLibraryOptions: " + what);
  };
  if (min_keypoints_per_image < 3) return bad("min_keypoints_per_image < 3");
  if (mask_erosion_px < 0) return bad("mask_erosion_px < 0");
  if (min_cluster_points < 3) return bad("min_cluster_points < 3");
  if (dense_stride_px < 1) return bad("dense_stride_px < 1");
  if (!(voxel_size_m > 0)) return bad("voxel_size_m must be > 0");
  if (!(max_keypoint_depth_m > 0)) return bad("max_keypoint_depth_m <= 0");
  return Status::Ok();
}

namespace {

struct VoxelSums {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int count = 0;
};

struct ObjectAccumulator {
  std::vector<ObjectPointSet> sets;
  std::unordered_map<VoxelKey, VoxelSums, VoxelKeyHash> voxels;
  std::vector<double> color_hist = std::vector<double>(kColorBins, 0.0);
};

int ColorBin(const cv::Vec3b& hsv) {
  const int h = std::min(kColorBinsH - 1, hsv[0] * kColorBinsH / 180);
  const int s = std::min(kColorBinsS - 1, hsv[1] * kColorBinsS / 256);
  const int v = std::min(kColorBinsV - 1, hsv[2] * kColorBinsV / 256);
  return (h * kColorBinsS + s) * kColorBinsV + v;
}

// Upright box of `points` (object frame = box frame, see the header): z
// up, x and y the sides of the minimum-area rectangle around the footprint.
ObjectBox UprightBox(const std::vector<Eigen::Vector3d>& points) {
  ObjectBox box;
  if (points.empty()) return box;
  std::vector<cv::Point2f> footprint;
  footprint.reserve(points.size());
  double z_lo = 1e300, z_hi = -1e300;
  for (const auto& p : points) {
    footprint.emplace_back(static_cast<float>(p.x()),
                           static_cast<float>(p.y()));
    z_lo = std::min(z_lo, p.z());
    z_hi = std::max(z_hi, p.z());
  }
  const cv::RotatedRect r = cv::minAreaRect(footprint);
  double yaw = r.angle * M_PI / 180.0;
  double length = r.size.width, width = r.size.height;
  if (length < width) {  // x along the longer side
    std::swap(length, width);
    yaw += M_PI / 2;
  }
  box.size_m = Eigen::Vector3d(length, width, z_hi - z_lo);
  box.world_from_object = Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(r.center.x, r.center.y, 0.5 * (z_lo + z_hi)));
  return box;
}

}  // namespace

int NormalHistogramBin(const Eigen::Vector3d& n) {
  const int z = std::clamp(static_cast<int>((n.z() + 1.0) * 0.5 * kNormalBinsZ),
                           0, kNormalBinsZ - 1);
  const double phi = std::atan2(n.y(), n.x());
  const int p =
      std::clamp(static_cast<int>((phi + M_PI) / (2 * M_PI) * kNormalBinsPhi),
                 0, kNormalBinsPhi - 1);
  return z * kNormalBinsPhi + p;
}

struct ObjectLibraryBuilder::Impl {
  InstanceTable instances;
  ObjectLibraryOptions options;
  ObjectLibraryBuildStats stats;
  std::map<int32_t, ObjectAccumulator> objects;

  Status Add(const ImageKey& key, const Camera& camera,
             const Rigid3d& world_from_camera, const cv::Mat& color,
             const cv::Mat& depth, const cv::Mat& ids);
  void AddDense(const Camera& camera, const Rigid3d& world_from_camera,
                const cv::Mat& color, const cv::Mat& depth, const cv::Mat& ids);
};

ObjectLibraryBuilder::ObjectLibraryBuilder(InstanceTable instances,
                                           ObjectLibraryOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->instances = std::move(instances);
  impl_->options = std::move(options);
}
ObjectLibraryBuilder::~ObjectLibraryBuilder() = default;
ObjectLibraryBuilder::ObjectLibraryBuilder(ObjectLibraryBuilder&&) noexcept =
    default;
const ObjectLibraryBuildStats& ObjectLibraryBuilder::stats() const {
  return impl_->stats;
}

Status ObjectLibraryBuilder::AddImage(const ImageKey& key, const Camera& camera,
                                      const Rigid3d& world_from_camera,
                                      const cv::Mat& color,
                                      const cv::Mat& depth_m,
                                      const cv::Mat& ids) {
  return impl_->Add(key, camera, world_from_camera, color, depth_m, ids);
}

Status ObjectLibraryBuilder::Impl::Add(
    const ImageKey& key, const Camera& camera, const Rigid3d& world_from_camera,
    const cv::Mat& color, const cv::Mat& depth, const cv::Mat& ids) {
  RIR_RETURN_IF_ERROR(options.Check());
  const cv::Size size(camera.width, camera.height);
  if (color.size() != size || color.type() != CV_8UC3 || depth.size() != size ||
      depth.type() != CV_32FC1 || ids.size() != size ||
      ids.type() != CV_32SC1) {
    return InvalidArgumentError(
        "ObjectLibraryBuilder: image tick " + std::to_string(key.tick) +
        " camera " + std::to_string(key.camera) +
        ": colour CV_8UC3, depth CV_32FC1 and ids CV_32SC1 of the camera's "
        "size expected");
  }
  ++stats.images;
  // The movable ids present, and their eroded masks.
  std::map<int32_t, cv::Mat> masks;
  for (int r = 0; r < ids.rows; ++r) {
    const int32_t* row = ids.ptr<int32_t>(r);
    for (int c = 0; c < ids.cols; ++c) {
      if (row[c] == 0 || masks.count(row[c])) continue;
      const InstanceInfo* info = instances.Find(row[c]);
      if (info != nullptr && info->movable) masks[row[c]] = cv::Mat();
    }
  }
  if (masks.empty()) return Status::Ok();
  ++stats.images_with_objects;
  const int e = options.mask_erosion_px;
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * e + 1, 2 * e + 1));
  cv::Mat any(size, CV_8U, cv::Scalar(0));
  for (auto& [id, mask] : masks) {
    cv::Mat m = ids == id;
    if (e > 0) cv::erode(m, m, kernel);
    mask = m;
    any |= m;
  }
  // SIFT only inside the objects: depth outside them is cleared, and the
  // detector runs where depth is valid (SiftOptions).
  cv::Mat object_depth(size, CV_32F, cv::Scalar(0));
  depth.copyTo(object_depth, any);
  RIR_ASSIGN_OR_RETURN(
      LiftedFeatures f,
      ExtractLiftedSift(camera, color, object_depth, options.sift));
  std::map<int32_t, std::vector<int>> rows;
  for (int i = 0; i < static_cast<int>(f.keypoints.size()); ++i) {
    const int u = std::clamp(static_cast<int>(std::lround(f.keypoints[i].pt.x)),
                             0, size.width - 1);
    const int v = std::clamp(static_cast<int>(std::lround(f.keypoints[i].pt.y)),
                             0, size.height - 1);
    const int32_t id = ids.at<int32_t>(v, u);
    if (f.points_camera[i].z() > options.max_keypoint_depth_m) continue;
    auto m = masks.find(id);
    if (m == masks.end() || m->second.at<uint8_t>(v, u) == 0) continue;
    rows[id].push_back(i);
  }
  for (const auto& [id, mask] : masks) {
    (void)mask;
    const std::vector<int>& r = rows[id];
    if (static_cast<int>(r.size()) < options.min_keypoints_per_image) {
      ++stats.small_sets;
      continue;
    }
    ObjectPointSet set;
    set.key = key;
    set.world_from_camera = world_from_camera;
    set.features.descriptors.create(static_cast<int>(r.size()), 128, CV_32F);
    for (size_t k = 0; k < r.size(); ++k) {
      set.features.keypoints.push_back(f.keypoints[r[k]]);
      set.features.points_camera.push_back(f.points_camera[r[k]]);
      f.descriptors.row(r[k]).convertTo(
          set.features.descriptors.row(static_cast<int>(k)), CV_32F);
    }
    set.features.num_detected = static_cast<int>(r.size());
    stats.keypoints += static_cast<int64_t>(r.size());
    ++stats.point_sets;
    objects[id].sets.push_back(std::move(set));
  }
  AddDense(camera, world_from_camera, color, depth, ids);
  return Status::Ok();
}

void ObjectLibraryBuilder::Impl::AddDense(const Camera& camera,
                                          const Rigid3d& world_from_camera,
                                          const cv::Mat& color,
                                          const cv::Mat& depth,
                                          const cv::Mat& ids) {
  cv::Mat hsv;
  cv::cvtColor(color, hsv, cv::COLOR_BGR2HSV);
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const double inv_voxel = 1.0 / options.voxel_size_m;
  auto lift = [&](int r, int c, Eigen::Vector3d* p) {
    const float z = depth.at<float>(r, c);
    if (!(z > 0) || !std::isfinite(z)) return false;
    *p = Eigen::Vector3d((c - camera.cx) * z / camera.fx,
                         (r - camera.cy) * z / camera.fy, z);
    return true;
  };
  const int s = options.dense_stride_px;
  for (int r = 1; r + 1 < ids.rows; r += s) {
    for (int c = 1; c + 1 < ids.cols; c += s) {
      const int32_t id = ids.at<int32_t>(r, c);
      if (id == 0) continue;
      auto it = objects.find(id);
      if (it == objects.end()) {
        const InstanceInfo* info = instances.Find(id);
        if (info == nullptr || !info->movable) continue;
        it = objects.emplace(id, ObjectAccumulator{}).first;
      }
      ObjectAccumulator& acc = it->second;
      acc.color_hist[ColorBin(hsv.at<cv::Vec3b>(r, c))] += 1.0;
      Eigen::Vector3d p;
      if (!lift(r, c, &p)) continue;
      const Eigen::Vector3d w = world_from_camera * p;
      const VoxelKey key{static_cast<int32_t>(std::floor(w.x() * inv_voxel)),
                         static_cast<int32_t>(std::floor(w.y() * inv_voxel)),
                         static_cast<int32_t>(std::floor(w.z() * inv_voxel))};
      VoxelSums& v = acc.voxels[key];
      v.point += w;
      ++v.count;
      // Normal: cross product of the neighbours' differences, all on the
      // same object, pointing towards the camera.
      Eigen::Vector3d l, rr, u, d;
      if (ids.at<int32_t>(r, c - 1) != id || ids.at<int32_t>(r, c + 1) != id ||
          ids.at<int32_t>(r - 1, c) != id || ids.at<int32_t>(r + 1, c) != id ||
          !lift(r, c - 1, &l) || !lift(r, c + 1, &rr) || !lift(r - 1, c, &u) ||
          !lift(r + 1, c, &d)) {
        continue;
      }
      Eigen::Vector3d n = (rr - l).cross(d - u);
      if (n.norm() < 1e-12) continue;
      n.normalize();
      if (n.dot(p) > 0) n = -n;
      v.normal += R * n;
    }
  }
}

StatusOr<ObjectLibrary> ObjectLibraryBuilder::Finish() {
  Impl& m = *impl_;
  ObjectLibrary library;
  for (auto& [id, acc] : m.objects) {
    if (acc.sets.empty()) continue;
    ObjectModel model;
    model.id = id;
    const InstanceInfo* info = m.instances.Find(id);
    model.category = info != nullptr ? info->category : "";
    model.num_images = static_cast<int>(acc.sets.size());
    ClusteringStats cs;
    RIR_ASSIGN_OR_RETURN(
        std::vector<ObjectCluster> clusters,
        MergeIntoClusters(std::move(acc.sets), m.options.clustering, &cs));
    m.stats.alignments += cs.alignments;
    m.stats.merges += cs.merges;
    m.stats.refused_by_pose += cs.refused_by_pose;
    m.stats.refused_repeated += cs.refused_repeated;
    for (ObjectCluster& c : clusters) {
      if (c.num_points() < m.options.min_cluster_points) {
        ++m.stats.dropped_clusters;
        continue;
      }
      model.clusters.push_back(std::move(c));
    }
    if (model.clusters.empty()) continue;
    // Box from the voxel centroids.
    std::vector<Eigen::Vector3d> centroids;
    centroids.reserve(acc.voxels.size());
    for (const auto& [key, v] : acc.voxels)
      centroids.push_back(v.point / v.count);
    std::sort(centroids.begin(), centroids.end(),
              [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                return std::lexicographical_compare(a.data(), a.data() + 3,
                                                    b.data(), b.data() + 3);
              });
    model.box = UprightBox(centroids);
    model.num_dense_points = static_cast<int64_t>(centroids.size());
    // Normals in the object frame.
    const Eigen::Matrix3d object_from_world =
        model.box.world_from_object.rotation.toRotationMatrix().transpose();
    std::vector<double> nh(kNormalBins, 0.0);
    double nsum = 0;
    for (const auto& [key, v] : acc.voxels) {
      if (v.normal.norm() < 1e-9) continue;
      const Eigen::Vector3d n = object_from_world * v.normal.normalized();
      nh[NormalHistogramBin(n)] += 1.0;
      model.mean_normal += n;
      nsum += 1.0;
    }
    if (nsum > 0) model.mean_normal /= nsum;
    model.normal_hist.resize(kNormalBins);
    for (int b = 0; b < kNormalBins; ++b) {
      model.normal_hist[b] = nsum > 0 ? static_cast<float>(nh[b] / nsum) : 0.f;
    }
    double csum = 0;
    for (double x : acc.color_hist) csum += x;
    model.color_hist.resize(kColorBins);
    for (int b = 0; b < kColorBins; ++b) {
      model.color_hist[b] =
          csum > 0 ? static_cast<float>(acc.color_hist[b] / csum) : 0.f;
    }
    library.objects.push_back(std::move(model));
  }
  m.objects.clear();
  if (m.options.detect_look_alikes) {
    int alignments = 0;
    RIR_RETURN_IF_ERROR(
        FindLookAlikes(m.options.clustering.pairwise, &library, &alignments));
    m.stats.alignments += alignments;
  }
  return library;
}

Status FindLookAlikes(const PairwiseOptions& options, ObjectLibrary* library,
                      int* alignments) {
  std::vector<ObjectModel>& objects = library->objects;
  for (ObjectModel& o : objects) o.look_alikes.clear();
  for (size_t i = 0; i < objects.size(); ++i) {
    for (size_t j = i + 1; j < objects.size(); ++j) {
      if (objects[i].category != objects[j].category) continue;
      bool alike = false;
      for (const ObjectCluster& a : objects[i].clusters) {
        std::vector<int> ra;
        const LiftedFeatures fa = ClusterFeatures(a, 3000, &ra);
        for (const ObjectCluster& b : objects[j].clusters) {
          std::vector<int> rb;
          const LiftedFeatures fb = ClusterFeatures(b, 3000, &rb);
          if (alignments != nullptr) ++*alignments;
          RIR_ASSIGN_OR_RETURN(PairwiseAlignment p, AlignPair(fa, fb, options));
          if (p.success) {
            alike = true;
            break;
          }
        }
        if (alike) break;
      }
      if (alike) {
        objects[i].look_alikes.push_back(objects[j].id);
        objects[j].look_alikes.push_back(objects[i].id);
      }
    }
  }
  for (ObjectModel& o : objects) {
    std::sort(o.look_alikes.begin(), o.look_alikes.end());
  }
  return Status::Ok();
}

}  // namespace rir
