#pragma once
// The background model of a place (paper §5.1, design §6): an OctoMap
// occupancy octree of the unmovable structure (walls, floor, furniture whose
// category is unmovable) built from the training images, and a side table
// of what each occupied leaf shows (instance id, category, mean colour).
// Testing renders it into a test view (background_render.h) and asks
// whether a test point lies in known-free space: a test pixel in front of
// the rendered surface in free space is evidence of a new or moved object.
//
// Building: every valid-depth pixel (every `pixel_stride`-th in both
// directions) casts a ray from the camera centre. The voxels the ray
// crosses before its end point are updated as free; the end point's voxel
// is updated as occupied only when the pixel shows structure. A movable
// object's surface thus stays out of the model while the free space in
// front of it is carved. Unlabelled pixels (0 in a propagated label map:
// the votes disagreed or no annotated image saw them) carve free space
// only unless `unlabelled_is_structure` (datasets whose labels mark objects
// only, e.g. APC's ground truth; an empty label map means "all structure").
// Rays beyond `max_range_m` are cut there and carve only. End points are
// discretised to voxel keys first (octomap's insertPointCloud with
// `discretize`): the pixels of one image falling in one voxel cast one ray.
// The tree is updated lazily (octomap's lazy_eval): its inner nodes are
// brought up to date, and equal children pruned, every 64 images and at
// Finish.
//
// Files (plugins/background/README.md has the byte layout):
//   background.bt           octomap's writeBinary: octovis and
//                           octomap::OcTree(path) open it
//   background_labels.bin   the side table, versioned little-endian binary:
//                           magic "RIRBGLBL", version, resolution, made_by,
//                           the category names, then one 36-byte record per
//                           occupied leaf (key, instance, category, BGR,
//                           hits, surface offset, normal, and the instance,
//                           category and BGR of the face behind)
// The side table is kept beside the tree instead of in a custom node type
// so that the .bt stays a plain OcTree every octomap tool reads (a custom
// node type writes a file only our code opens; ColorOcTree has colour but
// no labels, and octovis does not show custom payloads anyway).
//
// Octomap types stay in the .cc files (pimpl).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct BackgroundOptions {
  double resolution_m = 0.02;  // leaf edge
  int pixel_stride = 2;        // every n-th pixel in x and y casts a ray
  double max_range_m = 4.5;    // rays are cut here (and carve only)
  // Pixels nearer than this are skipped: parts of the robot in view (APC's
  // gripper at ~0.1 m), nothing of the place.
  double min_depth_m = 0.0;
  // Label 0 counts as structure (true) or carves only (false).
  bool unlabelled_is_structure = false;
  // Log-odds model: octomap's defaults (hit 0.7, miss 0.4, clamping 0.12 /
  // 0.97): a wall seen once is occupied, and carving it free needs more
  // misses than hits.
};

// One occupied leaf at the finest resolution.
struct BackgroundLeaf {
  uint16_t key[3] = {0, 0, 0};  // octomap OcTreeKey (depth 16)
  Eigen::Vector3f center_m = Eigen::Vector3f::Zero();  // world frame
  int32_t instance = 0;   // majority id of its front face's pixels, 0 = none
  uint16_t category = 0;  // index into BackgroundModel::categories()
  cv::Vec3b color_bgr{0, 0, 0};  // mean colour of its front face's pixels
  uint32_t hits = 0;             // pixels that ended in it
  // The mean of the pixels' end points (inside the voxel; quantised to
  // 1/254 of the edge) and the surface normal there (unit, from the mean
  // points of the leaf and its 26 neighbours; zero when fewer than three
  // are occupied; quantised to 1/127). The renderer intersects each pixel
  // ray with this plane: a voxel's centre is up to half an edge off the
  // surface, which on a floor seen at a grazing angle is many centimetres
  // of depth.
  Eigen::Vector3f surface_m = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  // The leaf's two faces. A surface thinner than a voxel (a wall between
  // two rooms whose faces lie in one plane, a partition, a door) shows each
  // room its own face: `instance`, `category` and `color_bgr` are what the
  // pixels seen from the side `normal` points to showed (the side with
  // more of the leaf's pixels: the normal is oriented towards it), the
  // `*_behind` fields what the pixels seen from the other side showed.
  // A leaf seen from one side only has instance and category 0 behind (the
  // model does not know what its back shows) and the front's colour; a
  // leaf without a normal has the same values in both.
  int32_t instance_behind = 0;
  uint16_t category_behind = 0;
  cv::Vec3b color_behind_bgr{0, 0, 0};

  // Whether a viewer at `eye_m` (world) sees the face `normal` points to
  // (also when the leaf has no normal).
  bool FrontFacing(const Eigen::Vector3f& eye_m) const {
    return normal.dot(eye_m - surface_m) >= 0;
  }
};

// What `rir place info` prints.
struct BackgroundSummary {
  double resolution_m = 0;
  int64_t occupied_leaves = 0;  // side-table records
  int64_t labelled_leaves = 0;  // with an instance id
  int64_t octree_nodes = 0;     // all nodes of the tree (free included)
  int64_t memory_bytes = 0;     // tree + side table in memory
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();  // occupied bounding box
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
  std::string made_by;
  std::string ToString() const;  // one line
};

// Where a world point lies for the model.
enum class BackgroundSpace { kFree, kOccupied, kUnknown };
const char* BackgroundSpaceName(BackgroundSpace s);

class BackgroundModel {
 public:
  BackgroundModel();
  ~BackgroundModel();
  BackgroundModel(BackgroundModel&&) noexcept;
  BackgroundModel& operator=(BackgroundModel&&) noexcept;

  double resolution_m() const;
  // Category names; index 0 is "" (no label).
  const std::vector<std::string>& categories() const;
  // The occupied leaves, sorted by key.
  const std::vector<BackgroundLeaf>& leaves() const;
  // The leaf containing `world_point`, or nullptr.
  const BackgroundLeaf* FindLeaf(const Eigen::Vector3d& world_point) const;
  BackgroundSummary Summary() const;
  const std::string& made_by() const;

  // kOccupied when the point's voxel or one within `margin_voxels` (in each
  // axis) is occupied; kFree when all of them are known free; else
  // kUnknown. The margin keeps a point on a surface (depth noise, a voxel's
  // quantisation) from counting as free.
  BackgroundSpace Query(const Eigen::Vector3d& world_point,
                        int margin_voxels = 1) const;
  // The same for pixel (u, v) of `camera` at depth `depth_m` (along the
  // optical axis) in the view world_from_camera.
  BackgroundSpace QueryPixel(const Camera& camera,
                             const Rigid3d& world_from_camera, double u,
                             double v, double depth_m,
                             int margin_voxels = 1) const;

  // Writes the tree with octomap's writeBinary and the side table, each
  // atomically. Errors name the file.
  Status Write(const std::string& bt_path,
               const std::string& labels_path) const;

  // For the renderer: a ray cast through the tree (octomap castRay) from
  // `origin` along `direction` up to `max_range_m`; true with the hit
  // voxel's centre when it meets an occupied voxel.
  bool CastRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
               double max_range_m, Eigen::Vector3d* hit) const;

  struct Impl;
  // For the builder and the loader (background_model.cc).
  explicit BackgroundModel(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

// One image's changes to a model under construction: the voxels its rays
// carve, the voxels they end in, and what its structure pixels saw there.
// Made by BackgroundBuilder::Prepare, consumed by Apply.
class BackgroundUpdate {
 public:
  BackgroundUpdate();
  ~BackgroundUpdate();
  BackgroundUpdate(BackgroundUpdate&&) noexcept;
  BackgroundUpdate& operator=(BackgroundUpdate&&) noexcept;

  struct Data;
  Data& data() { return *data_; }

 private:
  std::unique_ptr<Data> data_;
};

// Builds a model image by image. Insert(image) is Apply(Prepare(image)).
// Prepare does the per-pixel and per-ray work (about half an image's cost)
// without touching the model, so a caller may prepare the next images on
// other threads while Apply runs: Prepare is const and safe to call from
// several threads at once and concurrently with Apply; Apply is not (one
// thread, in image order — the result then equals inserting serially).
class BackgroundBuilder {
 public:
  // Fails on options out of range (resolution 1 mm .. 1 m, stride >= 1,
  // range > 0).
  static StatusOr<BackgroundBuilder> Create(const BackgroundOptions& options,
                                            const InstanceTable& instances);
  ~BackgroundBuilder();
  BackgroundBuilder(BackgroundBuilder&&) noexcept;
  BackgroundBuilder& operator=(BackgroundBuilder&&) noexcept;

  // Inserts one image: depth CV_32FC1 metres (0 = invalid), colour CV_8UC3
  // BGR (may be empty: leaves get black), labels CV_32SC1 instance ids of
  // the instance table (empty: every pixel is structure). Fails when sizes
  // or types disagree with the camera, or a label is not in the table.
  Status Insert(const Camera& camera, const Rigid3d& world_from_camera,
                const cv::Mat& depth, const cv::Mat& color,
                const cv::Mat& labels);
  // Insert in two steps (see above); the same checks and errors.
  StatusOr<BackgroundUpdate> Prepare(const Camera& camera,
                                     const Rigid3d& world_from_camera,
                                     const cv::Mat& depth, const cv::Mat& color,
                                     const cv::Mat& labels) const;
  void Apply(BackgroundUpdate update);
  int64_t images() const;
  int64_t rays() const;  // rays cast (after discretisation)

  // The model: leaves whose voxel is occupied in the final tree, each with
  // the majority instance of the structure pixels that ended in it.
  BackgroundModel Finish(const std::string& made_by);

 private:
  struct Impl;
  explicit BackgroundBuilder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Reads a model written by BackgroundModel::Write. Fails naming the file
// when it is missing, truncated, not ours, of another version, or when the
// two files are not a pair: the label table records the resolution, size
// and hash of the .bt written with it, checked before octomap reads the
// tree (octomap's reader does not check its input).
StatusOr<BackgroundModel> LoadBackground(const std::string& bt_path,
                                         const std::string& labels_path);

}  // namespace rir
