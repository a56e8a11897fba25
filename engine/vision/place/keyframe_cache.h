#pragma once
// Decoded keyframe images kept in memory up to a budget, least recently
// used first out (keyframes.h). A test run touches the few keyframes that
// overlap its current view, and the robot moves on slowly, so a budget far
// below the whole place still serves almost every request from memory: a
// place the size of the whole tea area (thousands of keyframes, 13 MB per
// decoded 640x480 rig frame) runs in the memory of a few hundred.
//
// Thread-safe. Get() hands out shared pointers: an image evicted while a
// caller still holds it stays valid for that caller (the budget counts
// what the cache holds, not what callers keep). Two threads asking for the
// same keyframe at once decode it once; the others wait for it.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

// The pixels of one keyframe.
struct KeyframeImages {
  std::vector<RgbdImage> images;  // per rig camera
  std::vector<cv::Mat> labels;    // per camera CV_32SC1; empty: none
  size_t bytes() const;           // of the decoded matrices
};

struct KeyframeCacheStats {
  int64_t requests = 0;  // Get() calls
  int64_t reads = 0;     // of them decoded from disk
  int64_t evictions = 0;
  size_t bytes = 0, peak_bytes = 0;  // held by the cache
  size_t frames = 0;                 // held by the cache
};

class KeyframeImageCache {
 public:
  // Reads keyframe `frame` from disk; errors name the file.
  using Decode = std::function<StatusOr<KeyframeImages>(size_t frame)>;

  // `budget_mb` <= 0: no limit (every keyframe stays once read).
  KeyframeImageCache(size_t num_frames, Decode decode, double budget_mb);

  // Keyframe `frame`'s images, read when the cache does not hold them.
  // Fails with OutOfRange for a frame past num_frames, or with the decode's
  // error (which is not cached: the next call tries again).
  StatusOr<std::shared_ptr<const KeyframeImages>> Get(size_t frame);

  // Changes the budget, evicting at once what no longer fits.
  void SetBudgetMb(double budget_mb);
  KeyframeCacheStats stats() const;

 private:
  using Result = StatusOr<std::shared_ptr<const KeyframeImages>>;
  struct Entry {
    std::shared_future<Result> images;
    bool ready = false;  // decoded and counted in bytes_
    size_t bytes = 0;
    std::list<size_t>::iterator lru;  // in lru_ once ready
  };
  void EvictLocked(size_t keep_frame);

  const size_t num_frames_;
  const Decode decode_;
  mutable std::mutex mu_;
  size_t budget_bytes_ = 0;  // 0: no limit
  std::unordered_map<size_t, Entry> entries_;
  std::list<size_t> lru_;  // most recently used first
  KeyframeCacheStats stats_;
};

}  // namespace rir
