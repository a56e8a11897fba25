#pragma once
// What the SfM holds per image, measured from the objects themselves (issue
// 5: the tea area's 85,628 images within 8 GB). Every heap block is counted
// by the allocator's own size of it (glibc malloc_usable_size plus its
// 8-byte chunk header; elsewhere the requested capacity), so the sums are
// what the heap really gives these objects, not what their sizes suggest.
// Used by rir_sfm_memory (memory_main.cc) on a real run's keypoints and
// pairs, and by the README's Memory section.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/vision/features/sift.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"

namespace rir::sfm {

// Bytes by component; `objects` is the inline size of the structs and
// vectors themselves (what an array of them takes), the rest heap blocks.
struct HeldBytes {
  int64_t objects = 0;
  int64_t points = 0;        // points_camera
  int64_t colors = 0;        // FrameKeypoints::colors
  int64_t coarse_depth = 0;  // CoarseDepth maps held by the frame
  int64_t keypoints = 0;     // cv::KeyPoint vectors
  int64_t descriptors = 0;   // descriptor matrices (their whole allocation)
  int64_t store_ids = 0;
  int64_t strings = 0;  // heap blocks of std::string (pair failures)
  int64_t inliers = 0;  // heap blocks of kept inlier index pairs

  int64_t total() const {
    return objects + points + colors + coarse_depth + keypoints + descriptors +
           store_ids + strings + inliers;
  }
  HeldBytes& operator+=(const HeldBytes& o);
  // One line "total T B: objects O, points P, ..." (bytes, zeros omitted),
  // each divided by `per` (e.g. the number of images; 1 = totals).
  std::string ToString(double per = 1) const;
};

// Heap bytes of the block behind `data` (0 for nullptr). With glibc: the
// usable size plus the chunk header; otherwise `requested`.
int64_t HeapBlockBytes(const void* data, size_t requested);
// Heap bytes of a std::string's characters (0 when stored inline).
int64_t StringHeapBytes(const std::string& s);

// One image's features as held in memory (heap blocks only).
HeldBytes AccountFeatures(const LiftedFeatures& f);
// A frame as sfm/Keypoints emits it (what the SfM collector holds per tick,
// not counting what its FeatureStore caches).
HeldBytes AccountFrame(const FrameKeypoints& frame);
// Pair records (e.g. SfmResult::pairs): inline size and failure strings.
HeldBytes AccountPairs(const std::vector<PairRecord>& pairs);

// The process's heap and resident size now, from glibc mallinfo2 and
// /proc/self/status (-1 where unavailable).
struct HeapFigures {
  int64_t rss_bytes = -1;
  int64_t heap_in_use_bytes = -1;  // allocated blocks, all arenas + mmap
  int64_t heap_free_bytes = -1;    // free blocks kept by malloc
  int64_t heap_mmap_bytes = -1;    // blocks served by mmap
};
HeapFigures MeasureHeap();

}  // namespace rir::sfm
