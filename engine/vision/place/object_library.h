#pragma once
// The object library of a place (paper §5.2): for every
// movable instance a mixture of SIFT clusters (object_clusters.h: 3D points
// with descriptors in the cluster's frame, plus the cluster's world pose at
// training time), its colour and surface-normal distributions, and an
// oriented 3D bounding box in the object frame; instances that look alike
// (twins) stay separate and list each other. Testing matches test keypoints
// against all clusters at once through ObjectDescriptorIndex.
//
//   ObjectLibraryBuilder builder(instances, options);
//   for each training image: builder.AddImage(key, camera, world_from_camera,
//                                             color, depth, label_ids);
//   RIR_ASSIGN_OR_RETURN(ObjectLibrary lib, builder.Finish());
//   RIR_RETURN_IF_ERROR(SaveObjectLibrary(lib, place + "/objects"));
//   RIR_ASSIGN_OR_RETURN(ObjectLibrary back, LoadObjectLibrary(dir));
//   RIR_ASSIGN_OR_RETURN(ObjectDescriptorIndex index,
//                        ObjectDescriptorIndex::Build(back));
//
// Dense statistics come from all labelled pixels with valid depth (every
// `dense_stride_px`-th pixel), lifted to world by the image's SfM pose and
// voxel-filtered (PCL's VoxelGrid done here with a hash map: the centroid
// of each voxel's points); normals by the cross product of the depth
// neighbours' 3D differences (PCL's IntegralImageNormalEstimation in its
// simplest form), accumulated per voxel. The box is the upright box of
// the voxel centroids: z up (training is planar, the world's z is the
// floor's normal, and objects in a room stand upright), x and y along the
// sides of the smallest rectangle around their footprint (cv::minAreaRect),
// the longer one x; origin = box centre; the object frame is the box frame.
// A PCA box (PCL's MomentOfInertiaEstimation's OBB) would tilt with the
// visible part of a near-cube and grow by up to 40 %, and its frame would
// cut the floor around the object. PCL is not a dependency (it would add
// ~265 packages to CI).

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/place/object_clusters.h"
#include "engine/vision/types.h"

namespace rir {

// HSV colour histogram: kColorBinsH x kColorBinsS x kColorBinsV bins over
// OpenCV's H 0..179, S and V 0..255; index (h * S + s) * V + v; sums to 1.
inline constexpr int kColorBinsH = 16, kColorBinsS = 4, kColorBinsV = 4;
inline constexpr int kColorBins = kColorBinsH * kColorBinsS * kColorBinsV;
// Normal histogram in the object frame: equal-area bins over the sphere,
// kNormalBinsZ bands of z = n.z in [-1, 1] by kNormalBinsPhi sectors of
// atan2(n.y, n.x) in [-pi, pi); index z * kNormalBinsPhi + phi; sums to 1.
inline constexpr int kNormalBinsZ = 8, kNormalBinsPhi = 16;
inline constexpr int kNormalBins = kNormalBinsZ * kNormalBinsPhi;
// The bin of unit normal `n` (any frame) in that layout.
int NormalHistogramBin(const Eigen::Vector3d& n);

struct ObjectBox {
  Rigid3d world_from_object;  // box centre, z up, x along the longer side
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  // extents along x, y, z
  // The 8 corners in world, corner i at (+-x/2, +-y/2, +-z/2) with bit 0 of
  // i = x sign, bit 1 = y, bit 2 = z (set = +).
  std::vector<Eigen::Vector3d> CornersWorld() const;
};

struct ObjectModel {
  int32_t id = 0;  // instance id of the place
  std::string category;
  std::vector<ObjectCluster> clusters;
  ObjectBox box;
  std::vector<float> color_hist;   // kColorBins
  std::vector<float> normal_hist;  // kNormalBins, object frame
  Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();  // object frame
  int64_t num_dense_points = 0;      // voxels behind the box and normals
  int num_images = 0;                // training images with a point set
  std::vector<int32_t> look_alikes;  // ids of twins (ascending)
};

struct ObjectLibrary {
  static constexpr const char* kFormat = "rir.object_library";
  static constexpr int kVersion = 1;
  std::vector<ObjectModel> objects;  // ascending id
  std::string made_by;               // node type or tool
  const ObjectModel* Find(int32_t id) const;
};

struct ObjectLibrarySummary {
  int objects = 0, clusters = 0;
  int64_t points = 0;  // keypoints over all clusters
  int look_alike_pairs = 0;
  std::string made_by;
};
ObjectLibrarySummary Summarize(const ObjectLibrary& library);

struct ObjectLibraryOptions {
  ClusterOptions clustering;
  SiftOptions sift = DefaultSift();
  // An image's keypoints of an object form a set only when there are at
  // least this many (fewer fix no pose with 3-point RANSAC reliably).
  int min_keypoints_per_image = 8;
  // Keypoints must lie this far inside the mask (erosion, px): a keypoint
  // on the boundary may lift onto the surface behind.
  int mask_erosion_px = 2;
  // Keypoints deeper than this are not used: a cluster's geometry is only
  // as good as its depths, and Kinect-class axial noise grows with z^2
  // (about 1.4 mm z^2/m^2: 5.7 mm at 2 m, Khoshelham & Elberink 2012).
  // Farther views of an object add noise, not accuracy; closer ones exist.
  double max_keypoint_depth_m = 2.0;
  // Clusters with fewer points are dropped: testing accepts a cluster's
  // match with at least clustering.pairwise.min_inliers inliers, so a
  // smaller cluster could never be recognised (default = min_inliers).
  int min_cluster_points = 12;
  // Dense statistics: every n-th pixel in x and y, voxel size (metres).
  int dense_stride_px = 2;
  double voxel_size_m = 0.01;
  // Twins: two objects of the same category look alike when a cluster of
  // one aligns with a cluster of the other under `clustering.pairwise`.
  bool detect_look_alikes = true;

  static SiftOptions DefaultSift() {
    SiftOptions s;
    s.max_features = 2000;
    s.descriptor_type = CV_32F;
    return s;
  }
  Status Check() const;
};

struct ObjectLibraryBuildStats {
  int images = 0;  // AddImage calls
  int images_with_objects = 0;
  int point_sets = 0;     // per image and object, kept
  int small_sets = 0;     // skipped: < min_keypoints_per_image
  int64_t keypoints = 0;  // in kept sets
  int alignments = 0, merges = 0;
  int refused_by_pose = 0;   // merges SfM contradicts (ClusterOptions)
  int refused_repeated = 0;  // too few distinctive inliers (ClusterOptions)
  int dropped_clusters = 0;  // < min_cluster_points
};

class ObjectLibraryBuilder {
 public:
  // `instances`: the place's table; only movable instances get models.
  ObjectLibraryBuilder(InstanceTable instances, ObjectLibraryOptions options);
  ~ObjectLibraryBuilder();
  ObjectLibraryBuilder(ObjectLibraryBuilder&&) noexcept;

  // One training image: colour CV_8UC3, depth CV_32FC1 metres (registered),
  // ids CV_32SC1 instance ids (0 = none), all of the camera's size.
  Status AddImage(const ImageKey& key, const Camera& camera,
                  const Rigid3d& world_from_camera, const cv::Mat& color,
                  const cv::Mat& depth_m, const cv::Mat& ids);
  // Clusters every object's sets, computes boxes, distributions and
  // look-alikes. Objects without any cluster are left out.
  StatusOr<ObjectLibrary> Finish();
  const ObjectLibraryBuildStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Marks objects of one category as look-alikes of each other when any of
// their clusters align (ObjectLibraryBuilder::Finish calls this).
Status FindLookAlikes(const PairwiseOptions& options, ObjectLibrary* library,
                      int* alignments = nullptr);

// One approximate nearest-neighbour index over all clusters' descriptors
// (cv::flann randomised KD-tree forest, L2).
class ObjectDescriptorIndex {
 public:
  struct Entry {
    int object = 0;   // index into ObjectLibrary::objects
    int cluster = 0;  // index into its clusters
    int point = 0;    // index into the cluster's points
  };
  struct Match {
    Entry entry;
    float distance = 0;  // L2 descriptor distance
  };
  struct Options {
    int trees = 4;    // KD-trees in the forest
    int checks = 64;  // leaves visited per query
  };

  // Copies the descriptors: the index does not refer to `library`.
  static StatusOr<ObjectDescriptorIndex> Build(const ObjectLibrary& library,
                                               Options options);
  static StatusOr<ObjectDescriptorIndex> Build(const ObjectLibrary& library) {
    return Build(library, Options{});
  }
  ObjectDescriptorIndex();
  ~ObjectDescriptorIndex();
  ObjectDescriptorIndex(ObjectDescriptorIndex&&) noexcept;
  ObjectDescriptorIndex& operator=(ObjectDescriptorIndex&&) noexcept;

  int size() const { return static_cast<int>(entries_.size()); }
  const Entry& entry(int row) const { return entries_[row]; }
  // The k nearest rows of each query row (N x 128, CV_32F or CV_8U):
  // result[i] has min(k, size()) matches, nearest first.
  StatusOr<std::vector<std::vector<Match>>> Query(const cv::Mat& queries,
                                                  int k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Entry> entries_;
};

// objects/library.yaml + objects/clusters.bin (format: object_library_io.cc
// and plugins/objects/README.md). Written atomically, bin first.
Status SaveObjectLibrary(const ObjectLibrary& library, const std::string& dir);
// Errors name the file: missing, truncated, another format or version, or
// counts disagreeing between library.yaml and clusters.bin.
StatusOr<ObjectLibrary> LoadObjectLibrary(const std::string& dir);
// For viewing: DIR/object_<id>_cluster_<k>.ply (points in world by the
// cluster's training pose, coloured by object) and DIR/object_<id>_box.ply
// (8 corners, 12 edges). Returns the number of files written.
StatusOr<int> ExportObjectPly(const ObjectLibrary& library,
                              const std::string& dir);

}  // namespace rir
