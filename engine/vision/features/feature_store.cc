#include "engine/vision/features/feature_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rir {
namespace {

constexpr uint32_t kMagic = 0x46524952;  // "RIRF"

// Fixed-size record header; the arrays follow in this order.
struct Header {
  uint32_t magic = kMagic;
  int32_t num_keypoints = 0;
  int32_t descriptor_cols = 0;
  int32_t descriptor_type = 0;
  int32_t num_detected = 0;
};

// A coarse depth record: this header, then per map int32 rows, cols,
// cell_px and rows x cols x 3 floats (min, median, max).
constexpr uint32_t kCoarseMagic = 0x44524952;  // "RIRD"
struct CoarseHeader {
  uint32_t magic = kCoarseMagic;
  int32_t num_maps = 0;
};

// cv::KeyPoint field by field (its layout is not a documented contract).
struct StoredKeypoint {
  float x, y, size, angle, response;
  int32_t octave, class_id;
};

template <typename T>
void Append(std::vector<char>* out, const T* data, size_t count) {
  const char* p = reinterpret_cast<const char*>(data);
  out->insert(out->end(), p, p + sizeof(T) * count);
}

// Records of features are "image N" (their ids are per image), the others
// "coarse depth record N".
std::string Where(const std::string& path, int64_t id, bool features = true) {
  return "feature store " + path +
         (features ? ", image " : ", coarse depth record ") +
         std::to_string(id);
}

}  // namespace

StatusOr<std::unique_ptr<FeatureStore>> FeatureStore::Create(
    const std::string& directory, size_t cache_bytes) {
  std::string pattern = directory + "/rir_features_XXXXXX";
  const int fd = mkstemp(pattern.data());
  if (fd < 0) {
    return FailedPreconditionError("feature store: cannot create a file in " +
                                   directory + ": " + std::strerror(errno));
  }
  return std::unique_ptr<FeatureStore>(
      new FeatureStore(pattern, fd, cache_bytes));
}

FeatureStore::FeatureStore(std::string path, int fd, size_t cache_bytes)
    : path_(std::move(path)), fd_(fd), cache_bytes_(cache_bytes) {}

FeatureStore::~FeatureStore() {
  close(fd_);
  unlink(path_.c_str());
}

size_t FeatureStore::MemoryBytes(const LiftedFeatures& f) {
  return sizeof(LiftedFeatures) + f.keypoints.size() * sizeof(cv::KeyPoint) +
         f.points_camera.size() * sizeof(Eigen::Vector3d) +
         f.descriptors.total() * f.descriptors.elemSize();
}

StatusOr<int64_t> FeatureStore::Put(const LiftedFeatures& f) {
  const size_t n = f.points_camera.size();
  if (static_cast<size_t>(f.descriptors.rows) != n || f.keypoints.size() != n ||
      (n > 0 && f.descriptors.type() != CV_8U &&
       f.descriptors.type() != CV_32F)) {
    return InvalidArgumentError(
        "feature store " + path_ + ": features have " +
        std::to_string(f.keypoints.size()) + " keypoints, " +
        std::to_string(n) + " points and " +
        std::to_string(f.descriptors.rows) + " descriptor rows of type " +
        std::to_string(f.descriptors.type()) +
        " (expected equal counts, CV_8U or CV_32F)");
  }
  Header h;
  h.num_keypoints = static_cast<int32_t>(n);
  h.descriptor_cols = f.descriptors.cols;
  h.descriptor_type = f.descriptors.type();
  h.num_detected = f.num_detected;
  std::vector<char> bytes;
  Append(&bytes, &h, 1);
  for (const cv::KeyPoint& k : f.keypoints) {
    const StoredKeypoint s{k.pt.x,     k.pt.y,   k.size,    k.angle,
                           k.response, k.octave, k.class_id};
    Append(&bytes, &s, 1);
  }
  for (const Eigen::Vector3d& p : f.points_camera) Append(&bytes, p.data(), 3);
  const cv::Mat d =
      f.descriptors.isContinuous() ? f.descriptors : f.descriptors.clone();
  if (n > 0) Append(&bytes, d.ptr<char>(), d.total() * d.elemSize());
  return Write(bytes, Kind::kFeatures);
}

StatusOr<int64_t> FeatureStore::Write(const std::vector<char>& bytes,
                                      Kind kind) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int64_t id = static_cast<int64_t>(records_.size());
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t w = pwrite(fd_, bytes.data() + written,
                             bytes.size() - written, end_ + written);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      return InternalError(Where(path_, id, kind == Kind::kFeatures) +
                           ": write failed: " + std::strerror(errno));
    }
    written += static_cast<size_t>(w);
  }
  records_.push_back({end_, static_cast<int64_t>(bytes.size()), kind});
  end_ += static_cast<int64_t>(bytes.size());
  return id;
}

StatusOr<int64_t> FeatureStore::Put(LiftedFeatures&& f) {
  RIR_ASSIGN_OR_RETURN(const int64_t id,
                       Put(static_cast<const LiftedFeatures&>(f)));
  const size_t bytes = MemoryBytes(f);
  Remember(id, std::make_shared<const LiftedFeatures>(std::move(f)), bytes);
  return id;
}

StatusOr<std::vector<char>> FeatureStore::Read(
    int64_t id, Kind kind, std::shared_ptr<const void>* cached) {
  Record record;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (id < 0 || id >= static_cast<int64_t>(records_.size())) {
      return NotFoundError(Where(path_, id, kind == Kind::kFeatures) +
                           ": no such record (" +
                           std::to_string(records_.size()) + " stored)");
    }
    record = records_[id];
    if (record.kind != kind) {
      return InvalidArgumentError(
          Where(path_, id, kind == Kind::kFeatures) + ": holds " +
          (record.kind == Kind::kFeatures ? "features" : "coarse depth") +
          ", asked for " +
          (kind == Kind::kFeatures ? "features" : "coarse depth"));
    }
    auto it = cached_.find(id);
    if (it != cached_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second);
      *cached = it->second->data;
      return std::vector<char>();
    }
    ++reads_from_file_;
  }
  std::vector<char> bytes(record.bytes);
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t r =
        pread(fd_, bytes.data() + got, bytes.size() - got, record.offset + got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      return DataLossError(Where(path_, id, kind == Kind::kFeatures) +
                           ": short read at byte " +
                           std::to_string(record.offset + got) + ": " +
                           (r == 0 ? "end of file" : std::strerror(errno)));
    }
    got += static_cast<size_t>(r);
  }
  return bytes;
}

StatusOr<std::shared_ptr<const LiftedFeatures>> FeatureStore::Get(int64_t id) {
  std::shared_ptr<const void> cached;
  RIR_ASSIGN_OR_RETURN(std::vector<char> bytes,
                       Read(id, Kind::kFeatures, &cached));
  if (cached) return std::static_pointer_cast<const LiftedFeatures>(cached);
  Header h;
  if (bytes.size() >= sizeof(h)) std::memcpy(&h, bytes.data(), sizeof(h));
  const size_t n = static_cast<size_t>(h.num_keypoints);
  const size_t elem = CV_ELEM_SIZE(h.descriptor_type);
  const size_t expected = sizeof(Header) + n * sizeof(StoredKeypoint) +
                          n * 3 * sizeof(double) + n * h.descriptor_cols * elem;
  if (bytes.size() < sizeof(h) || h.magic != kMagic ||
      expected != bytes.size()) {
    return DataLossError(Where(path_, id) +
                         ": corrupt record (bad magic or size)");
  }
  auto f = std::make_shared<LiftedFeatures>();
  f->num_detected = h.num_detected;
  const char* p = bytes.data() + sizeof(Header);
  f->keypoints.resize(n);
  for (size_t i = 0; i < n; ++i, p += sizeof(StoredKeypoint)) {
    StoredKeypoint s;
    std::memcpy(&s, p, sizeof(s));
    f->keypoints[i] = cv::KeyPoint(s.x, s.y, s.size, s.angle, s.response,
                                   s.octave, s.class_id);
  }
  f->points_camera.resize(n);
  for (size_t i = 0; i < n; ++i, p += 3 * sizeof(double)) {
    std::memcpy(f->points_camera[i].data(), p, 3 * sizeof(double));
  }
  f->descriptors.create(static_cast<int>(n), h.descriptor_cols,
                        h.descriptor_type);
  if (n > 0) std::memcpy(f->descriptors.data, p, n * h.descriptor_cols * elem);
  std::shared_ptr<const LiftedFeatures> shared = std::move(f);
  Remember(id, shared, MemoryBytes(*shared));
  return shared;
}

size_t FeatureStore::MemoryBytes(const std::vector<CoarseDepth>& maps) {
  size_t bytes = sizeof(maps) + maps.size() * sizeof(CoarseDepth);
  for (const CoarseDepth& m : maps) {
    bytes += m.min_med_max.total() * m.min_med_max.elemSize();
  }
  return bytes;
}

StatusOr<int64_t> FeatureStore::PutCoarseDepth(
    std::vector<CoarseDepth>&& maps) {
  std::vector<char> bytes;
  const CoarseHeader h{kCoarseMagic, static_cast<int32_t>(maps.size())};
  Append(&bytes, &h, 1);
  for (size_t c = 0; c < maps.size(); ++c) {
    const cv::Mat& m = maps[c].min_med_max;
    if (!m.empty() && m.type() != CV_32FC3) {
      return InvalidArgumentError("feature store " + path_ +
                                  ": coarse depth map " + std::to_string(c) +
                                  " has type " + std::to_string(m.type()) +
                                  ", expected CV_32FC3 or empty");
    }
    const int32_t dims[3] = {m.rows, m.cols, maps[c].cell_px};
    Append(&bytes, dims, 3);
    for (int i = 0; i < m.rows; ++i) {
      Append(&bytes, m.ptr<float>(i), static_cast<size_t>(m.cols) * 3);
    }
  }
  RIR_ASSIGN_OR_RETURN(const int64_t id, Write(bytes, Kind::kCoarseDepth));
  const size_t memory = MemoryBytes(maps);
  Remember(id,
           std::make_shared<const std::vector<CoarseDepth>>(std::move(maps)),
           memory);
  return id;
}

StatusOr<std::shared_ptr<const std::vector<CoarseDepth>>>
FeatureStore::GetCoarseDepth(int64_t id) {
  std::shared_ptr<const void> cached;
  RIR_ASSIGN_OR_RETURN(std::vector<char> bytes,
                       Read(id, Kind::kCoarseDepth, &cached));
  if (cached) {
    return std::static_pointer_cast<const std::vector<CoarseDepth>>(cached);
  }
  const auto corrupt = [&] {
    return DataLossError(Where(path_, id, false) +
                         ": corrupt record (bad magic or size)");
  };
  CoarseHeader h;
  if (bytes.size() < sizeof(h)) return corrupt();
  std::memcpy(&h, bytes.data(), sizeof(h));
  if (h.magic != kCoarseMagic || h.num_maps < 0) return corrupt();
  auto maps = std::make_shared<std::vector<CoarseDepth>>(h.num_maps);
  size_t at = sizeof(h);
  for (CoarseDepth& map : *maps) {
    int32_t dims[3];
    if (bytes.size() < at + sizeof(dims)) return corrupt();
    std::memcpy(dims, bytes.data() + at, sizeof(dims));
    at += sizeof(dims);
    map.cell_px = dims[2];
    const size_t floats = static_cast<size_t>(dims[0]) * dims[1] * 3;
    if (dims[0] < 0 || dims[1] < 0 ||
        bytes.size() < at + floats * sizeof(float)) {
      return corrupt();
    }
    if (floats == 0) continue;
    map.min_med_max.create(dims[0], dims[1], CV_32FC3);
    std::memcpy(map.min_med_max.data, bytes.data() + at,
                floats * sizeof(float));
    at += floats * sizeof(float);
  }
  if (at != bytes.size()) return corrupt();
  std::shared_ptr<const std::vector<CoarseDepth>> shared = std::move(maps);
  Remember(id, shared, MemoryBytes(*shared));
  return shared;
}

void FeatureStore::Remember(int64_t id, std::shared_ptr<const void> data,
                            size_t bytes) {
  if (bytes > cache_bytes_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (cached_.count(id) > 0) return;  // another reader was faster
  lru_.push_front({id, std::move(data), bytes});
  cached_[id] = lru_.begin();
  cached_bytes_ += bytes;
  while (cached_bytes_ > cache_bytes_) {
    cached_bytes_ -= lru_.back().bytes;
    cached_.erase(lru_.back().id);
    lru_.pop_back();
  }
}

int64_t FeatureStore::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int64_t>(records_.size());
}

int64_t FeatureStore::file_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return end_;
}

size_t FeatureStore::cached_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cached_bytes_;
}

int64_t FeatureStore::reads_from_file() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reads_from_file_;
}

}  // namespace rir
