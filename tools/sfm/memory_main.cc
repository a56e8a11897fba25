// rir_sfm_memory DATASET [MAX_FRAMES [CACHE_MB]] — what the SfM holds per
// image, measured (memory_accounting.h). Extracts keypoints frame by frame
// exactly as sfm/Keypoints does (ExtractFrameKeypoints + SpillToStore into
// a FeatureStore with a CACHE_MB cache, default 1024, the node's default),
// keeps every frame as the SfM collector does, and prints per image:
//  - the frame's heap blocks by component (what the collector holds);
//  - the store's cache (FeatureStore::cached_bytes);
//  - the process's heap in use and RSS growth (glibc mallinfo2), so that
//    what the components do not explain (allocator overhead, fragmentation)
//    shows as a difference, not a guess.
// Then runs RunPanoramicSfm (default SfmOptions, 2 threads) and prints the
// pair records it returns, per image, the heap after the run, the SfM's wall
// time and how many records it read from the store's file (cache misses).
// Example: rir_sfm_memory /tmp/sfm4/Kfix 200

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>

#include "engine/vision/io/dataset.h"
#include "engine/vision/features/feature_store.h"
#include "plugins/sfm/pipeline/keypoints.h"
#include "plugins/sfm/pipeline/memory_accounting.h"

namespace {

using rir::sfm::HeapFigures;

void PrintHeap(const char* when, const HeapFigures& h, const HeapFigures& ref,
               double images) {
  const double mib = 1 << 20;
  std::cout << when << ": RSS " << h.rss_bytes / mib << " MiB, heap in use "
            << h.heap_in_use_bytes / mib << " MiB, free in heap "
            << h.heap_free_bytes / mib << " MiB";
  if (images > 0) {
    std::cout << "; growth per image: RSS "
              << (h.rss_bytes - ref.rss_bytes) / images << " B, in use "
              << (h.heap_in_use_bytes - ref.heap_in_use_bytes) / images << " B";
  }
  std::cout << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::cerr << "usage: rir_sfm_memory DATASET [MAX_FRAMES [CACHE_MB]]\n";
    return 2;
  }
  const int64_t max_frames = argc > 2 ? std::atoll(argv[2]) : 0;
  const int64_t cache_mb = argc > 3 ? std::atoll(argv[3]) : 1024;
  if (max_frames < 0 || cache_mb < 0) {
    std::cerr << "rir_sfm_memory: MAX_FRAMES and CACHE_MB must be >= 0\n";
    return 2;
  }
  auto reader = rir::OpenDataset(argv[1], {});
  if (!reader.ok()) {
    std::cerr << "rir_sfm_memory: " << reader.status() << "\n";
    return 1;
  }
  // As sfm/Keypoints: SIFT's buffers stay in the heap (changes what RSS
  // keeps after a free, so it must match the real run).
  rir::KeepImageBuffersInHeap();
  const char* tmp = std::getenv("TMPDIR");
  auto created = rir::FeatureStore::Create(
      tmp != nullptr && *tmp != '\0' ? tmp : "/tmp",
      static_cast<size_t>(cache_mb) << 20);
  if (!created.ok()) {
    std::cerr << "rir_sfm_memory: " << created.status() << "\n";
    return 1;
  }
  std::shared_ptr<rir::FeatureStore> store = std::move(*created);
  const rir::Rig rig = (*reader)->rig();
  int64_t n_frames = (*reader)->num_frames();
  if (max_frames > 0 && max_frames < n_frames) n_frames = max_frames;

  // The reference is taken after the first frame: the SIFT buffers and the
  // reader's first allocations are then in place and are not per image.
  std::vector<rir::sfm::FrameKeypoints> frames;
  HeapFigures ref;
  int64_t ref_images = 0;
  for (int64_t n = 0; n < n_frames; ++n) {
    auto k = [&]() -> rir::StatusOr<rir::sfm::FrameKeypoints> {
      RIR_ASSIGN_OR_RETURN(rir::RigFrame frame, (*reader)->ReadFrame(n));
      RIR_ASSIGN_OR_RETURN(rir::sfm::FrameKeypoints fk,
                           rir::sfm::ExtractFrameKeypoints(rig, frame, {}));
      RIR_RETURN_IF_ERROR(rir::sfm::SpillToStore(store, &fk));
      return fk;
    }();
    if (!k.ok()) {
      std::cerr << "rir_sfm_memory: " << k.status() << "\n";
      return 1;
    }
    frames.push_back(std::move(*k));
    if (n == 0) {
      ref = rir::sfm::MeasureHeap();
      ref_images = static_cast<int64_t>(rig.cameras.size());
    }
  }
  const double images = static_cast<double>(n_frames * rig.cameras.size());
  rir::sfm::HeldBytes held;
  int64_t keypoints = 0;
  for (const auto& f : frames) {
    held += rir::sfm::AccountFrame(f);
    for (const auto& i : f.images) keypoints += i.points_camera.size();
  }
  held.objects += frames.capacity() * sizeof(frames[0]);
  std::cout << "dataset " << argv[1] << ": " << n_frames << " frames, "
            << images << " images, " << keypoints / images
            << " keypoints per image, cache " << cache_mb << " MiB\n";
  std::cout << "held by the frames, per image: " << held.ToString(images)
            << "\n";
  std::cout << "feature cache: " << store->cached_bytes() / images
            << " B per image (FeatureStore::MemoryBytes), "
            << store->file_bytes() / images << " B per image in the file\n";
  const HeapFigures end = rir::sfm::MeasureHeap();
  PrintHeap("after the first frame", ref, ref, 0);
  PrintHeap("streams done", end, ref, images - ref_images);
  const double explained =
      (held.total() + static_cast<double>(store->cached_bytes())) / images;
  std::cout << "explained per image (frames + cache): " << explained << " B\n";

  rir::sfm::SfmOptions options;
  const int64_t reads_before = store->reads_from_file();
  const auto t0 = std::chrono::steady_clock::now();
  auto result = rir::sfm::RunPanoramicSfm(rig, frames, options);
  const double sfm_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  if (!result.ok()) {
    std::cerr << "rir_sfm_memory: " << result.status() << "\n";
    return 1;
  }
  int64_t aligned = 0, accepted = 0;
  for (const auto& p : result->pairs) {
    aligned += p.aligned;
    accepted += p.accepted;
  }
  const rir::sfm::HeldBytes pairs = rir::sfm::AccountPairs(result->pairs);
  std::cout << "pairs: " << result->pairs.size() / images << " tried, "
            << aligned / images << " aligned, " << accepted / images
            << " accepted per image; sizeof(PairRecord) "
            << sizeof(rir::sfm::PairRecord) << " B\n";
  std::cout << "pair records, per image: " << pairs.ToString(images) << "\n";
  const std::string report = result->ReportJson();
  std::cout << "report.json: " << report.size() / images << " B per image\n";
  PrintHeap("after the SfM", rir::sfm::MeasureHeap(), ref, images - ref_images);
  std::cout << "SfM " << sfm_s << " s wall, "
            << store->reads_from_file() - reads_before
            << " records read from the file (cache misses)\n";
  std::cout << "placed "
            << result->world_from_base.size() - result->num_flagged() << " / "
            << result->world_from_base.size() << "\n";
  return 0;
}
