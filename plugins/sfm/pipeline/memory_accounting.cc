#include "plugins/sfm/pipeline/memory_accounting.h"

#include <fstream>
#include <sstream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rir::sfm {
namespace {

template <typename T>
int64_t VectorBytes(const std::vector<T>& v) {
  return HeapBlockBytes(v.data(), v.capacity() * sizeof(T));
}

// A cv::Mat's whole allocation (a row subset keeps its parent alive) plus
// its reference-counted header (UMatData). OpenCV's allocator may align
// the block by hand, so the requested size is counted, not the chunk's.
int64_t MatBytes(const cv::Mat& m) {
  if (m.u == nullptr) return 0;
  return static_cast<int64_t>(m.u->size + sizeof(cv::UMatData));
}

}  // namespace

int64_t HeapBlockBytes(const void* data, size_t requested) {
  if (data == nullptr) return 0;
#if defined(__GLIBC__)
  // operator new is malloc in libstdc++: the chunk is the usable size plus
  // the size field in front of it.
  return static_cast<int64_t>(malloc_usable_size(const_cast<void*>(data)) +
                              sizeof(size_t));
#else
  return static_cast<int64_t>(requested);
#endif
}

int64_t StringHeapBytes(const std::string& s) {
  // Short strings live inside the object (small-string optimisation).
  const char* inline_begin = reinterpret_cast<const char*>(&s);
  const char* inline_end = inline_begin + sizeof(std::string);
  if (s.data() >= inline_begin && s.data() < inline_end) return 0;
  return HeapBlockBytes(s.data(), s.capacity() + 1);
}

HeldBytes& HeldBytes::operator+=(const HeldBytes& o) {
  objects += o.objects;
  points += o.points;
  colors += o.colors;
  coarse_depth += o.coarse_depth;
  keypoints += o.keypoints;
  descriptors += o.descriptors;
  store_ids += o.store_ids;
  strings += o.strings;
  inliers += o.inliers;
  return *this;
}

std::string HeldBytes::ToString(double per) const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(per == 1 ? 0 : 1);
  out << "total " << total() / per << " B";
  const std::pair<const char*, int64_t> parts[] = {
      {"objects", objects},     {"points", points},
      {"colors", colors},       {"coarse_depth", coarse_depth},
      {"keypoints", keypoints}, {"descriptors", descriptors},
      {"store_ids", store_ids}, {"strings", strings},
      {"inliers", inliers}};
  const char* sep = ": ";
  for (const auto& [name, bytes] : parts) {
    if (bytes == 0) continue;
    out << sep << name << " " << bytes / per;
    sep = ", ";
  }
  return out.str();
}

HeldBytes AccountFeatures(const LiftedFeatures& f) {
  HeldBytes b;
  b.points = VectorBytes(f.points_camera);
  b.keypoints = VectorBytes(f.keypoints);
  b.descriptors = MatBytes(f.descriptors);
  return b;
}

HeldBytes AccountFrame(const FrameKeypoints& frame) {
  HeldBytes b;
  b.objects = sizeof(FrameKeypoints) +
              frame.images.capacity() * sizeof(LiftedFeatures) +
              frame.colors.capacity() * sizeof(frame.colors[0]) +
              frame.coarse_depth.capacity() * sizeof(CoarseDepth);
  // The vectors of per-camera objects are heap blocks too: count their
  // allocator overhead beyond the inline sizes above.
  b.objects += VectorBytes(frame.images) -
               frame.images.capacity() * sizeof(LiftedFeatures);
  b.objects += VectorBytes(frame.colors) -
               frame.colors.capacity() * sizeof(frame.colors[0]);
  b.objects += VectorBytes(frame.coarse_depth) -
               frame.coarse_depth.capacity() * sizeof(CoarseDepth);
  for (const LiftedFeatures& f : frame.images) b += AccountFeatures(f);
  for (const auto& c : frame.colors) b.colors += VectorBytes(c);
  for (const CoarseDepth& d : frame.coarse_depth) {
    b.coarse_depth += MatBytes(d.min_med_max);
  }
  b.store_ids = VectorBytes(frame.store_ids);
  return b;
}

HeldBytes AccountPairs(const std::vector<PairRecord>& pairs) {
  HeldBytes b;
  b.objects = static_cast<int64_t>(pairs.size() * sizeof(PairRecord));
  for (const PairRecord& p : pairs) {
    b.strings += StringHeapBytes(p.failure) + StringHeapBytes(p.depth.failure) +
                 StringHeapBytes(p.rig.failure);
  }
  return b;
}

HeapFigures MeasureHeap() {
  HeapFigures h;
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) {
      h.rss_bytes = std::stoll(line.substr(6)) * 1024;  // "VmRSS:  123 kB"
    }
  }
#if defined(__GLIBC__) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 33)
  const struct mallinfo2 m = mallinfo2();
  h.heap_in_use_bytes = static_cast<int64_t>(m.uordblks + m.hblkhd);
  h.heap_free_bytes = static_cast<int64_t>(m.fordblks);
  h.heap_mmap_bytes = static_cast<int64_t>(m.hblkhd);
#endif
  return h;
}

}  // namespace rir::sfm
