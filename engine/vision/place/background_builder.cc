// BackgroundBuilder: rays of one image into voxel updates (Prepare), and
// the updates into the octree and the per-leaf side table (Apply).
//
// Why a hand-written key table: octomap's KeySet is a node-based
// std::unordered_set, and deduplicating the ~10^6 voxel keys the rays of
// one image cross spent a third of the build in malloc and free. An open-
// addressing table of packed 48-bit keys, sized to the image, does the same
// with two flat arrays.

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "engine/vision/place/background_internal.h"
#include "engine/vision/place/background_model.h"

namespace rir {
namespace {

// Open addressing with linear probing over PackKey values (48 bits used,
// so all ones marks an empty slot). Grows at half load.
template <typename V>
class KeyTable {
 public:
  explicit KeyTable(size_t expected) {
    size_t cap = 1024;
    while (cap < 2 * expected) cap *= 2;
    Reset(cap);
  }
  // The value of `key`, value-initialised when new (*inserted true).
  V& Insert(uint64_t key, bool* inserted) {
    if (2 * (size_ + 1) > keys_.size()) Grow();
    size_t i = Slot(key);
    while (keys_[i] != kEmpty) {
      if (keys_[i] == key) {
        *inserted = false;
        return values_[i];
      }
      i = (i + 1) & mask_;
    }
    keys_[i] = key;
    values_[i] = V{};
    ++size_;
    *inserted = true;
    return values_[i];
  }
  const V* Find(uint64_t key) const {
    for (size_t i = Slot(key); keys_[i] != kEmpty; i = (i + 1) & mask_) {
      if (keys_[i] == key) return &values_[i];
    }
    return nullptr;
  }
  template <typename F>
  void ForEach(F&& f) const {
    for (size_t i = 0; i < keys_.size(); ++i) {
      if (keys_[i] != kEmpty) f(keys_[i], values_[i]);
    }
  }
  size_t size() const { return size_; }
  // Empties the table, keeping its capacity.
  void Clear() {
    std::fill(keys_.begin(), keys_.end(), kEmpty);
    size_ = 0;
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  size_t Slot(uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_;
  }
  void Reset(size_t cap) {
    keys_.assign(cap, kEmpty);
    values_.assign(cap, V{});
    mask_ = cap - 1;
    size_ = 0;
  }
  void Grow() {
    std::vector<uint64_t> keys = std::move(keys_);
    std::vector<V> values = std::move(values_);
    Reset(keys.size() * 2);
    bool inserted;
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] != kEmpty) Insert(keys[i], &inserted) = values[i];
    }
  }
  std::vector<uint64_t> keys_;
  std::vector<V> values_;
  size_t mask_ = 0, size_ = 0;
};

// An end voxel of one image: the first end point in it (the ray's target)
// and whether a structure pixel ended there.
struct End {
  octomap::point3d point;
  bool occupied = false;
};

octomap::OcTreeKey UnpackKey(uint64_t packed) {
  return octomap::OcTreeKey(static_cast<uint16_t>(packed & 0xFFFF),
                            static_cast<uint16_t>((packed >> 16) & 0xFFFF),
                            static_cast<uint16_t>((packed >> 32) & 0xFFFF));
}

// Per-voxel accumulation of the structure pixels that ended in it. The
// instance votes keep the three most frequent ids (a voxel rarely sees
// more: a replaced slot loses only the rarest id's count), each with the
// sum of its pixels' colours and of the unit directions from the voxel to
// their cameras: once the leaf's normal is known (Finish), the directions
// tell which face of a surface thinner than a voxel each id was seen on.
struct Vote {
  int32_t id = 0;
  uint32_t count = 0;
  uint32_t bgr_sum[3] = {0, 0, 0};
  float dir_sum[3] = {0, 0, 0};
};

struct Accum {
  uint32_t hits = 0;
  float offset_sum[3] = {0, 0, 0};  // end points minus the voxel centre
  std::array<Vote, 3> votes{};

  void Add(int32_t id, const cv::Vec3b& bgr, const Eigen::Vector3f& offset,
           const Eigen::Vector3f& to_camera) {
    for (int c = 0; c < 3; ++c) offset_sum[c] += offset[c];
    ++hits;
    int slot = -1, weakest = 0;
    for (int i = 0; i < 3 && slot < 0; ++i) {
      if (votes[i].count > 0 && votes[i].id == id) slot = i;
      if (votes[i].count < votes[weakest].count) weakest = i;
    }
    if (slot < 0) {
      slot = weakest;
      votes[slot] = Vote{id, 0, {0, 0, 0}, {0, 0, 0}};
    }
    Vote& v = votes[slot];
    ++v.count;
    for (int c = 0; c < 3; ++c) v.bgr_sum[c] += bgr[c];
    for (int c = 0; c < 3; ++c) v.dir_sum[c] += to_camera[c];
  }
};

// What one face of a leaf showed: the majority id among the votes on it
// and their mean colour; count 0 when no vote was on it.
struct Face {
  int32_t id = 0;
  uint32_t count = 0;
  cv::Vec3b bgr{0, 0, 0};
};

// The face made of the votes whose side[i] is `want` (+1: the normal's
// side, -1: the other); want 0 takes every vote.
Face FaceOf(const std::array<Vote, 3>& votes, const std::array<int, 3>& side,
            int want) {
  Face f;
  uint64_t bgr[3] = {0, 0, 0};
  uint32_t best = 0;
  for (int i = 0; i < 3; ++i) {
    const Vote& v = votes[i];
    if (v.count == 0 || (want != 0 && side[i] != want)) continue;
    f.count += v.count;
    for (int c = 0; c < 3; ++c) bgr[c] += v.bgr_sum[c];
    if (v.count > best) best = v.count, f.id = v.id;
  }
  for (int c = 0; c < 3 && f.count > 0; ++c) {
    f.bgr[c] = static_cast<uint8_t>((bgr[c] + f.count / 2) / f.count);
  }
  return f;
}

// Lazy octree updates skip the inner nodes; the tree is brought up to date
// (inner occupancy, pruning of equal children) every this many images, so
// that carved free space does not pile up as unpruned leaves, and at
// Finish.
constexpr int64_t kPruneEveryImages = 64;

}  // namespace

// A structure pixel's contribution to its end voxel's side-table entry.
struct Seen {
  uint64_t key;
  int32_t id;
  cv::Vec3b bgr;
  Eigen::Vector3f offset;
  Eigen::Vector3f to_camera;  // unit, from the end point to the camera
};

struct BackgroundUpdate::Data {
  std::vector<uint64_t> free_keys;      // carved, none of them an end point
  std::vector<uint64_t> occupied_keys;  // end voxels of structure pixels
  std::vector<Seen> seen;               // in pixel order
  int64_t rays = 0;                     // distinct end voxels, one ray each
};

BackgroundUpdate::BackgroundUpdate() : data_(std::make_unique<Data>()) {}
BackgroundUpdate::~BackgroundUpdate() = default;
BackgroundUpdate::BackgroundUpdate(BackgroundUpdate&&) noexcept = default;
BackgroundUpdate& BackgroundUpdate::operator=(BackgroundUpdate&&) noexcept =
    default;

struct BackgroundBuilder::Impl {
  Impl(const BackgroundOptions& o, const InstanceTable& t)
      : options(o), instances(t), tree(o.resolution_m) {}
  BackgroundOptions options;
  InstanceTable instances;
  octomap::OcTree tree;  // Prepare uses only its key arithmetic
  std::unordered_map<uint64_t, Accum> accum;
  int64_t images = 0;
  int64_t rays = 0;
};

BackgroundBuilder::BackgroundBuilder(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}
BackgroundBuilder::~BackgroundBuilder() = default;
BackgroundBuilder::BackgroundBuilder(BackgroundBuilder&&) noexcept = default;
BackgroundBuilder& BackgroundBuilder::operator=(BackgroundBuilder&&) noexcept =
    default;
int64_t BackgroundBuilder::images() const { return impl_->images; }
int64_t BackgroundBuilder::rays() const { return impl_->rays; }

StatusOr<BackgroundBuilder> BackgroundBuilder::Create(
    const BackgroundOptions& options, const InstanceTable& instances) {
  if (!(options.resolution_m >= 0.001 && options.resolution_m <= 1.0)) {
    return InvalidArgumentError(
        "background: resolution_m must be in "
        "[0.001, 1] m");
  }
  if (options.pixel_stride < 1) {
    return InvalidArgumentError("background: pixel_stride must be >= 1");
  }
  if (!(options.max_range_m > 0)) {
    return InvalidArgumentError("background: max_range_m must be > 0");
  }
  return BackgroundBuilder(std::make_unique<Impl>(options, instances));
}

Status BackgroundBuilder::Insert(const Camera& camera,
                                 const Rigid3d& world_from_camera,
                                 const cv::Mat& depth, const cv::Mat& color,
                                 const cv::Mat& labels) {
  RIR_ASSIGN_OR_RETURN(
      BackgroundUpdate update,
      Prepare(camera, world_from_camera, depth, color, labels));
  Apply(std::move(update));
  return Status::Ok();
}

StatusOr<BackgroundUpdate> BackgroundBuilder::Prepare(
    const Camera& camera, const Rigid3d& world_from_camera,
    const cv::Mat& depth, const cv::Mat& color, const cv::Mat& labels) const {
  const Impl& b = *impl_;
  const cv::Size size(camera.width, camera.height);
  if (depth.type() != CV_32FC1 || depth.size() != size) {
    return InvalidArgumentError("background: depth of camera " + camera.name +
                                " is not CV_32FC1 of the camera's size");
  }
  if (!color.empty() && (color.type() != CV_8UC3 || color.size() != size)) {
    return InvalidArgumentError("background: colour of camera " + camera.name +
                                " is not CV_8UC3 of the camera's size");
  }
  if (!labels.empty() && (labels.type() != CV_32SC1 || labels.size() != size)) {
    return InvalidArgumentError("background: labels of camera " + camera.name +
                                " are not CV_32SC1 of the camera's size");
  }
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d t = world_from_camera.translation;
  const octomap::point3d origin(t.x(), t.y(), t.z());
  const double max_range = b.options.max_range_m;
  const int stride = b.options.pixel_stride;
  BackgroundUpdate update;
  BackgroundUpdate::Data& u = update.data();
  // End voxels of this image: one ray each (octomap's discretised update).
  // The tables and the ray are the thread's scratch: fresh ones per image
  // (megabytes each) cost more in page faults than the rays.
  thread_local KeyTable<End> ends(1 << 16);
  thread_local KeyTable<char> carved(1 << 20);
  thread_local octomap::KeyRay ray;
  ends.Clear();
  carved.Clear();
  int32_t last_id = -1;
  bool last_structure = false;
  for (int r = 0; r < depth.rows; r += stride) {
    const float* d_row = depth.ptr<float>(r);
    const cv::Vec3b* c_row = color.empty() ? nullptr : color.ptr<cv::Vec3b>(r);
    const int32_t* l_row = labels.empty() ? nullptr : labels.ptr<int32_t>(r);
    for (int c = 0; c < depth.cols; c += stride) {
      const double d = d_row[c];
      if (!(d > 0) || !std::isfinite(d) || d < b.options.min_depth_m) continue;
      bool structure = true;
      int32_t id = 0;
      if (l_row != nullptr) {
        id = l_row[c];
        if (id == 0) {
          structure = b.options.unlabelled_is_structure;
        } else if (id == last_id) {
          structure = last_structure;
        } else {
          const InstanceInfo* info = b.instances.Find(id);
          if (info == nullptr) {
            return InvalidArgumentError(
                "background: label " + std::to_string(id) + " of camera " +
                camera.name + " is not in the instance table");
          }
          structure = !info->movable;
          last_id = id, last_structure = structure;
        }
      }
      Eigen::Vector3d p =
          R * Eigen::Vector3d((c - camera.cx) / camera.fx * d,
                              (r - camera.cy) / camera.fy * d, d) +
          t;
      const double range = (p - t).norm();
      if (range > max_range) {
        p = t + (p - t) * (max_range / range);
        structure = false;  // a cut ray carves only
      }
      // octomap's points are float: the key, the ray's end and the side
      // table's offset all come from the float point, so that a point on a
      // voxel face (a plane of the synthetic rooms) falls in one voxel for
      // all three.
      const octomap::point3d point(static_cast<float>(p.x()),
                                   static_cast<float>(p.y()),
                                   static_cast<float>(p.z()));
      octomap::OcTreeKey key;
      if (!b.tree.coordToKeyChecked(point, key)) continue;
      const uint64_t packed = PackKey(key);
      bool inserted;
      End& end = ends.Insert(packed, &inserted);
      if (inserted) end.point = point;
      end.occupied |= structure;
      if (structure) {
        const octomap::point3d offset = point - b.tree.keyToCoord(key);
        // The direction here, on the preparing thread, not in the serial
        // Apply.
        const octomap::point3d to_camera = (origin - point).normalized();
        u.seen.push_back(
            {packed, id, c_row ? c_row[c] : cv::Vec3b(0, 0, 0),
             Eigen::Vector3f(offset.x(), offset.y(), offset.z()),
             Eigen::Vector3f(to_camera.x(), to_camera.y(), to_camera.z())});
      }
    }
  }
  // Every voxel a ray crosses, once; a voxel that is an occupied end point
  // of this image is not also carved by it.
  ends.ForEach([&](uint64_t packed, const End& end) {
    if (end.occupied) u.occupied_keys.push_back(packed);
    if (!b.tree.computeRayKeys(origin, end.point, ray)) return;
    bool inserted;
    for (const octomap::OcTreeKey& k : ray)
      carved.Insert(PackKey(k), &inserted);
  });
  u.rays = static_cast<int64_t>(ends.size());
  u.free_keys.reserve(carved.size());
  carved.ForEach([&](uint64_t k, char) {
    const End* e = ends.Find(k);
    if (e == nullptr || !e->occupied) u.free_keys.push_back(k);
  });
  // The updates of one image touch distinct voxels, so their order does
  // not change the tree.
  return update;
}

void BackgroundBuilder::Apply(BackgroundUpdate update) {
  Impl& b = *impl_;
  const BackgroundUpdate::Data& u = update.data();
  for (const uint64_t k : u.free_keys) {
    b.tree.updateNode(UnpackKey(k), false, /*lazy_eval=*/true);
  }
  for (const uint64_t k : u.occupied_keys) {
    b.tree.updateNode(UnpackKey(k), true, /*lazy_eval=*/true);
  }
  for (const Seen& s : u.seen) {
    b.accum[s.key].Add(s.id, s.bgr, s.offset, s.to_camera);
  }
  b.rays += u.rays;
  if (++b.images % kPruneEveryImages == 0) {
    b.tree.updateInnerOccupancy();
    b.tree.prune();
  }
}

BackgroundModel BackgroundBuilder::Finish(const std::string& made_by) {
  Impl& b = *impl_;
  b.tree.updateInnerOccupancy();
  b.tree.prune();
  auto model = std::make_unique<BackgroundModel::Impl>(b.options.resolution_m);
  model->made_by = made_by;
  // The occupied leaves with their votes, in key order.
  std::vector<std::pair<BackgroundLeaf, const Accum*>> found;
  found.reserve(b.accum.size());
  for (const auto& [packed, acc] : b.accum) {
    const octomap::OcTreeKey key = UnpackKey(packed);
    const octomap::OcTreeNode* node = b.tree.search(key);
    if (node == nullptr || !b.tree.isNodeOccupied(node)) continue;
    BackgroundLeaf leaf;
    for (int i = 0; i < 3; ++i) leaf.key[i] = key[i];
    const octomap::point3d c = b.tree.keyToCoord(key);
    leaf.center_m = Eigen::Vector3f(c.x(), c.y(), c.z());
    leaf.hits = acc.hits;
    const float half = static_cast<float>(b.options.resolution_m / 2);
    Eigen::Vector3f offset(acc.offset_sum[0], acc.offset_sum[1],
                           acc.offset_sum[2]);
    offset /= static_cast<float>(acc.hits);
    leaf.surface_m = leaf.center_m + QuantiseOffset(offset, half);
    found.emplace_back(leaf, &acc);
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.first.key, a.first.key + 3,
                                        b.first.key, b.first.key + 3);
  });
  model->leaves.reserve(found.size());
  for (const auto& f : found) model->leaves.push_back(f.first);
  model->tree.swapContent(b.tree);
  model->BuildIndex();
  EstimateNormals(model.get());
  // Each face's label and colour from the votes seen on it (the sign of
  // the normal against the sum of their camera directions); the normal
  // turns towards the face with more pixels.
  std::map<std::string, uint16_t> category_index;
  const auto category_of = [&](int32_t id) -> uint16_t {
    const InstanceInfo* info = b.instances.Find(id);
    if (info == nullptr) return 0;
    auto [it, inserted] = category_index.try_emplace(
        info->category, static_cast<uint16_t>(model->categories.size()));
    if (inserted) model->categories.push_back(info->category);
    return it->second;
  };
  for (size_t i = 0; i < found.size(); ++i) {
    BackgroundLeaf& leaf = model->leaves[i];
    const std::array<Vote, 3>& votes = found[i].second->votes;
    std::array<int, 3> side{0, 0, 0};
    bool two_faces = false;
    if (leaf.normal.squaredNorm() > 0) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f d(votes[k].dir_sum[0], votes[k].dir_sum[1],
                                votes[k].dir_sum[2]);
        side[k] = leaf.normal.dot(d) >= 0 ? 1 : -1;
      }
      Face front = FaceOf(votes, side, 1), back = FaceOf(votes, side, -1);
      if (back.count > front.count) {
        leaf.normal = -leaf.normal;
        for (int& k : side) k = -k;
      }
      two_faces = front.count > 0 && back.count > 0;
    }
    const Face front = FaceOf(votes, side, two_faces ? 1 : 0);
    // A face no pixel saw shows no label: the back of a surface seen from
    // one side only may be another room's face (a wall whose two faces'
    // points fall in two layers of voxels, each layer's leaves seen by
    // one room). Its colour stays the front's, the best guess.
    Face back = front;
    if (two_faces) {
      back = FaceOf(votes, side, -1);
    } else if (leaf.normal.squaredNorm() > 0) {
      back.id = 0;
    }
    leaf.instance = front.id;
    leaf.color_bgr = front.bgr;
    leaf.category = category_of(front.id);
    leaf.instance_behind = back.id;
    leaf.color_behind_bgr = back.bgr;
    leaf.category_behind = category_of(back.id);
  }
  b.accum.clear();
  return BackgroundModel(std::move(model));
}

}  // namespace rir
