#include "engine/vision/place/keyframe_cache.h"

#include <algorithm>
#include <string>
#include <utility>

namespace rir {
namespace {

size_t MatBytes(const cv::Mat& m) {
  return m.empty() ? 0 : m.total() * m.elemSize();
}

size_t ToBytes(double budget_mb) {
  return budget_mb > 0 ? static_cast<size_t>(budget_mb * 1024.0 * 1024.0) : 0;
}

}  // namespace

size_t KeyframeImages::bytes() const {
  size_t n = 0;
  for (const RgbdImage& image : images) {
    n += MatBytes(image.color) + MatBytes(image.depth);
  }
  for (const cv::Mat& l : labels) n += MatBytes(l);
  return n;
}

KeyframeImageCache::KeyframeImageCache(size_t num_frames, Decode decode,
                                       double budget_mb)
    : num_frames_(num_frames),
      decode_(std::move(decode)),
      budget_bytes_(ToBytes(budget_mb)) {}

StatusOr<std::shared_ptr<const KeyframeImages>> KeyframeImageCache::Get(
    size_t frame) {
  if (frame >= num_frames_) {
    return OutOfRangeError("keyframe " + std::to_string(frame) + " of " +
                           std::to_string(num_frames_));
  }
  std::shared_future<Result> pending;
  std::promise<Result> promise;
  bool decode = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.requests;
    auto it = entries_.find(frame);
    if (it != entries_.end()) {
      if (it->second.ready) lru_.splice(lru_.begin(), lru_, it->second.lru);
      pending = it->second.images;
    } else {
      Entry e;
      e.images = promise.get_future().share();
      pending = e.images;
      entries_.emplace(frame, std::move(e));
      decode = true;
      ++stats_.reads;
    }
  }
  if (!decode) return pending.get();  // held, or being read by another thread

  StatusOr<KeyframeImages> decoded = decode_(frame);
  Result result =
      decoded.ok()
          ? Result(std::make_shared<const KeyframeImages>(std::move(*decoded)))
          : Result(decoded.status());
  promise.set_value(result);
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(frame);
  if (!result.ok()) {  // not cached: a later call reads again
    entries_.erase(it);
    return result;
  }
  Entry& e = it->second;
  e.ready = true;
  e.bytes = (*result)->bytes();
  lru_.push_front(frame);
  e.lru = lru_.begin();
  stats_.bytes += e.bytes;
  stats_.peak_bytes = std::max(stats_.peak_bytes, stats_.bytes);
  EvictLocked(frame);
  return result;
}

void KeyframeImageCache::EvictLocked(size_t keep_frame) {
  if (budget_bytes_ == 0) return;
  // From the least recently used end; the frame just read stays even when
  // it alone exceeds the budget (its caller holds it anyway).
  while (stats_.bytes > budget_bytes_ && !lru_.empty() &&
         lru_.back() != keep_frame) {
    const size_t victim = lru_.back();
    lru_.pop_back();
    auto it = entries_.find(victim);
    stats_.bytes -= it->second.bytes;
    entries_.erase(it);
    ++stats_.evictions;
  }
}

void KeyframeImageCache::SetBudgetMb(double budget_mb) {
  std::lock_guard<std::mutex> lock(mu_);
  budget_bytes_ = ToBytes(budget_mb);
  EvictLocked(lru_.empty() ? num_frames_ : lru_.front());
}

KeyframeCacheStats KeyframeImageCache::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  KeyframeCacheStats s = stats_;
  s.frames = lru_.size();
  return s;
}

}  // namespace rir
