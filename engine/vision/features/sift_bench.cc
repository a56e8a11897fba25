// Benchmarks of lifted SIFT and descriptor matching per 640x480 image
// (the SfM's speed goal), each against a baseline measured in the same run:
// the simpler code (CV_32F descriptors; matching by two
// cv::BFMatcher::knnMatch passes, forward k = 2 and reverse k = 1), kept
// below verbatim in behaviour. The matching benchmarks first check that the
// new code gives exactly the baseline's matches and skip with an error when
// it does not, so a ratio is never reported for a different result.
// Real 7-Scenes frames are read from $RIR_DATA_DIR.
//
//   sift_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
//   RIR_BENCH_HEAP_BUFFERS=1 sift_bench ...   (with KeepImageBuffersInHeap)
//
// CPU time is the whole process's (MeasureProcessCPUTime: OpenCV's worker
// threads count). The two-thread benchmarks run two extractions at once as
// the engine's two workers do, and report wall-clock images per second.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "engine/vision/features/sift.h"

namespace rir {
namespace {

struct Frame {
  cv::Mat color, depth_m;
  bool ok = false;
};

Camera SevenScenesCamera() {
  Camera camera;
  camera.fx = camera.fy = 585.0;
  camera.cx = 320.0;
  camera.cy = 240.0;
  return camera;
}

const Frame& CachedFrame(int index) {
  static Frame frames[2];
  static bool read[2] = {false, false};
  Frame& f = frames[index - 8];
  if (!read[index - 8]) {
    read[index - 8] = true;
    const char* dir = std::getenv("RIR_DATA_DIR");
    if (dir == nullptr) return f;
    char stem[64];
    std::snprintf(stem, sizeof(stem), "/frame-%06d", index);
    const std::string base = std::string(dir) + "/7scenes-redkitchen-a" + stem;
    f.color = cv::imread(base + ".color.png", cv::IMREAD_COLOR);
    const cv::Mat mm = cv::imread(base + ".depth.png", cv::IMREAD_UNCHANGED);
    if (f.color.empty() || mm.type() != CV_16UC1) return f;
    mm.convertTo(f.depth_m, CV_32F, 1e-3);
    f.depth_m.setTo(0.0f, mm == 65535);  // Kinect "no depth"
    f.ok = true;
  }
  return f;
}

// Baseline: the plain SIFT call (float descriptors), without the
// lifting that both variants share.
void BaselineSift(const cv::Mat& color, const cv::Mat& depth_m) {
  cv::Mat gray;
  cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
  const cv::Mat mask = depth_m > 0.0f;
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(1000, 3, 0.04, 10.0, 1.6);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(gray, mask, keypoints, descriptors);
  benchmark::DoNotOptimize(descriptors.data);
}

// Arg 0: baseline SIFT call; 1: ExtractLiftedSift (CV_8U descriptors).
void BM_Sift(benchmark::State& state) {
  const Frame& f = CachedFrame(8);
  if (!f.ok) {
    state.SkipWithError("7-Scenes frame 8 not found under RIR_DATA_DIR");
    return;
  }
  const Camera camera = SevenScenesCamera();
  for (auto _ : state) {
    if (state.range(0) == 0) {
      BaselineSift(f.color, f.depth_m);
    } else {
      StatusOr<LiftedFeatures> lifted =
          ExtractLiftedSift(camera, f.color, f.depth_m);
      benchmark::DoNotOptimize(lifted.ok());
    }
  }
  state.SetLabel(state.range(0) == 0 ? "baseline" : "ExtractLiftedSift");
}
BENCHMARK(BM_Sift)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// Two extractions at a time (the engine's two workers); arg = OpenCV
// threads (cv::setNumThreads; -1 = OpenCV's default).
void BM_SiftTwoWorkers(benchmark::State& state) {
  const Frame& f = CachedFrame(8);
  if (!f.ok) {
    state.SkipWithError("7-Scenes frame 8 not found under RIR_DATA_DIR");
    return;
  }
  const int saved = cv::getNumThreads();
  if (state.thread_index() == 0) cv::setNumThreads(state.range(0));
  const Camera camera = SevenScenesCamera();
  for (auto _ : state) {
    StatusOr<LiftedFeatures> lifted =
        ExtractLiftedSift(camera, f.color, f.depth_m);
    benchmark::DoNotOptimize(lifted.ok());
  }
  if (state.thread_index() == 0) cv::setNumThreads(saved);
  state.counters["images_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SiftTwoWorkers)
    ->Arg(-1)
    ->Arg(1)
    ->Threads(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Baseline matching: two BFMatcher passes.
std::vector<cv::DMatch> BaselineMatch(const cv::Mat& query,
                                      const cv::Mat& train) {
  cv::BFMatcher matcher(cv::NORM_L2, false);
  std::vector<std::vector<cv::DMatch>> forward, reverse;
  matcher.knnMatch(query, train, forward, 2);
  matcher.knnMatch(train, query, reverse, 1);
  std::vector<int> reverse_best(train.rows, -1);
  for (const auto& m : reverse) {
    if (!m.empty()) reverse_best[m[0].queryIdx] = m[0].trainIdx;
  }
  std::vector<cv::DMatch> out;
  for (const auto& knn : forward) {
    if (knn.empty()) continue;
    if (knn.size() > 1 && knn[0].distance >= 0.8 * knn[1].distance) continue;
    if (reverse_best[knn[0].trainIdx] != knn[0].queryIdx) continue;
    out.push_back(knn[0]);
  }
  return out;  // forward order is query order already
}

// 1000 real descriptors from each of frames 8 and 9, in `type`.
bool RealDescriptors(int type, cv::Mat* a, cv::Mat* b) {
  const Frame& fa = CachedFrame(8);
  const Frame& fb = CachedFrame(9);
  if (!fa.ok || !fb.ok) return false;
  SiftOptions options;
  options.max_features = 1400;  // some are dropped for lack of depth
  options.detect_on_valid_depth_only = false;
  options.max_relative_depth_spread = 1e9;
  options.descriptor_type = type;
  const Camera camera = SevenScenesCamera();
  StatusOr<LiftedFeatures> la =
      ExtractLiftedSift(camera, fa.color, fa.depth_m, options);
  StatusOr<LiftedFeatures> lb =
      ExtractLiftedSift(camera, fb.color, fb.depth_m, options);
  if (!la.ok() || !lb.ok() || la->descriptors.rows < 1000 ||
      lb->descriptors.rows < 1000) {
    return false;
  }
  *a = la->descriptors.rowRange(0, 1000).clone();
  *b = lb->descriptors.rowRange(0, 1000).clone();
  return true;
}

bool SameMatches(const std::vector<cv::DMatch>& x,
                 const std::vector<cv::DMatch>& y) {
  if (x.size() != y.size()) return false;
  for (size_t i = 0; i < x.size(); ++i) {
    if (x[i].queryIdx != y[i].queryIdx || x[i].trainIdx != y[i].trainIdx ||
        x[i].distance != y[i].distance) {
      return false;
    }
  }
  return true;
}

// Arg 0: baseline on CV_32F; 1: MatchDescriptors on CV_32F; 2: on CV_8U.
void BM_Match1000x1000(benchmark::State& state) {
  cv::Mat a32, b32, a8, b8;
  if (!RealDescriptors(CV_32F, &a32, &b32) ||
      !RealDescriptors(CV_8U, &a8, &b8)) {
    state.SkipWithError("7-Scenes frames 8/9 not found under RIR_DATA_DIR");
    return;
  }
  const std::vector<cv::DMatch> expected = BaselineMatch(a32, b32);
  const int variant = static_cast<int>(state.range(0));
  const cv::Mat& a = variant == 2 ? a8 : a32;
  const cv::Mat& b = variant == 2 ? b8 : b32;
  if (variant != 0) {
    StatusOr<std::vector<cv::DMatch>> m = MatchDescriptors(a, b);
    if (!m.ok() || !SameMatches(*m, expected)) {
      state.SkipWithError("MatchDescriptors differs from the baseline");
      return;
    }
  }
  size_t matches = 0;
  for (auto _ : state) {
    if (variant == 0) {
      matches = BaselineMatch(a, b).size();
    } else {
      StatusOr<std::vector<cv::DMatch>> m = MatchDescriptors(a, b);
      matches = m.ok() ? m->size() : 0;
    }
    benchmark::DoNotOptimize(matches);
  }
  state.SetLabel(variant == 0   ? "baseline BFMatcher x2, CV_32F"
                 : variant == 1 ? "one distance matrix, CV_32F"
                                : "one distance matrix, CV_8U");
  state.counters["matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_Match1000x1000)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace rir

// RIR_BENCH_HEAP_BUFFERS=1 calls rir::KeepImageBuffersInHeap() first (it is
// process-wide and cannot be undone, so compare two runs of this binary).
int main(int argc, char** argv) {
  const char* heap = std::getenv("RIR_BENCH_HEAP_BUFFERS");
  if (heap != nullptr && std::string(heap) == "1") {
    rir::KeepImageBuffersInHeap();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
