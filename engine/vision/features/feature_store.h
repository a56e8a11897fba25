#pragma once
// Lifted keypoints of many images spilled to one temporary file, with a
// bounded in-memory cache (the memory goal: the tea area's 85,628
// images, each with hundreds of lifted keypoints at 183 bytes apiece, within
// an 8 GB budget that bundle adjustment also needs). Writers append an image's
// LiftedFeatures and get an id back; readers ask for an id and get a shared,
// immutable copy, read from the file unless it is still cached. The cache keeps
// the most recently used images up to `cache_bytes` (an image larger than the
// budget is returned but not kept). Meant for a pass that touches images in a
// local order (sequential pairs, one segment at a time) with occasional far
// reads (loop verification), which reload from the file.
//
// The store also keeps frames' coarse depth maps (depth_check.h: ~14 KB per
// 640x480 image, the largest per-image item the SfM held besides the
// descriptors), under ids of the same sequence, cached in the same budget.
//
// Thread safety: all methods may be called concurrently. The file is
// private to the store and removed by the destructor; it is scratch space,
// not a result, so it is not written atomically. Errors (cannot create or
// write the file, an unknown id, a short read) name the file and the id.
//
//   RIR_ASSIGN_OR_RETURN(std::unique_ptr<FeatureStore> store,
//                        FeatureStore::Create("/tmp", 512 << 20));
//   RIR_ASSIGN_OR_RETURN(int64_t id, store->Put(features));
//   RIR_ASSIGN_OR_RETURN(std::shared_ptr<const LiftedFeatures> f,
//                        store->Get(id));

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/features/sift.h"
#include "engine/vision/geometry/depth_check.h"

namespace rir {

class FeatureStore {
 public:
  // Creates the store's file in `directory` (which must exist).
  static StatusOr<std::unique_ptr<FeatureStore>> Create(
      const std::string& directory, size_t cache_bytes);
  ~FeatureStore();
  FeatureStore(const FeatureStore&) = delete;
  FeatureStore& operator=(const FeatureStore&) = delete;

  // Appends one image's features (descriptors CV_8U or CV_32F, one row per
  // keypoint and per 3D point); returns its id (0, 1, 2, ...). Inconsistent
  // features (rows and points differ) are an error, nothing is written.
  StatusOr<int64_t> Put(const LiftedFeatures& features);
  // The same, and the image enters the cache (moved, not copied): a run
  // whose images all fit in the cache never reads the file.
  StatusOr<int64_t> Put(LiftedFeatures&& features);
  // The features of image `id`, bit-identical to what was put. An id of a
  // coarse-depth record is an error.
  StatusOr<std::shared_ptr<const LiftedFeatures>> Get(int64_t id);

  // One frame's coarse depth maps, one per camera (an empty map stands for
  // an image without depth; others must be CV_32FC3); returns its id. The
  // maps enter the cache (moved). Bad maps are an error, nothing is written.
  StatusOr<int64_t> PutCoarseDepth(std::vector<CoarseDepth>&& maps);
  // The maps of record `id`, bit-identical to what was put (an id of a
  // features record is an error).
  StatusOr<std::shared_ptr<const std::vector<CoarseDepth>>> GetCoarseDepth(
      int64_t id);

  int64_t size() const;             // records stored (images, depth maps)
  int64_t file_bytes() const;       // bytes in the file
  size_t cached_bytes() const;      // bytes held by the cache now
  int64_t reads_from_file() const;  // Get* calls that missed the cache
  const std::string& path() const { return path_; }

  // Bytes an image's features take in memory (what the cache counts).
  static size_t MemoryBytes(const LiftedFeatures& features);
  static size_t MemoryBytes(const std::vector<CoarseDepth>& maps);

 private:
  enum class Kind : uint8_t { kFeatures, kCoarseDepth };
  struct Record {
    int64_t offset = 0;
    int64_t bytes = 0;
    Kind kind = Kind::kFeatures;
  };
  struct Cached {
    int64_t id;
    std::shared_ptr<const void> data;  // LiftedFeatures or CoarseDepth maps
    size_t bytes;
  };
  FeatureStore(std::string path, int fd, size_t cache_bytes);
  StatusOr<int64_t> Write(const std::vector<char>& bytes, Kind kind);
  // Either the cached object (*cached set) or the record's bytes.
  StatusOr<std::vector<char>> Read(int64_t id, Kind kind,
                                   std::shared_ptr<const void>* cached);
  void Remember(int64_t id, std::shared_ptr<const void> data, size_t bytes);

  const std::string path_;
  const int fd_;
  const size_t cache_bytes_;
  mutable std::mutex mutex_;
  std::vector<Record> records_;
  int64_t end_ = 0;
  // Most recently used first; the map points into the list.
  std::list<Cached> lru_;
  std::unordered_map<int64_t, decltype(lru_)::iterator> cached_;
  size_t cached_bytes_ = 0;
  int64_t reads_from_file_ = 0;
};

}  // namespace rir
