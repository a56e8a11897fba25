// Benchmarks of the shared geometry, per 640x480 image (issue 3 goals:
// warp <= 3 ms, RANSAC on 1000 matches with 50 % outliers <= 2 ms).
// Real 7-Scenes frames are read from $RIR_DATA_DIR (default: the shared
// data folder beside the source tree); benchmarks that need them report an
// error when they are missing instead of timing something else.
//
//   geometry_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
//
// Against an earlier commit's build of this benchmark (medians and ratios):
//
//   tools/bench_baseline.sh REV geometry_bench --benchmark_filter=Warp
//
// CPU time is the whole process's (MeasureProcessCPUTime), so that OpenCV's
// worker threads in SIFT and matching are counted; on a shared machine it is
// the better figure, wall time includes waiting for a core.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>

#include "engine/vision/features/sift.h"
#include "engine/vision/geometry/rigid3_estimator.h"
#include "engine/vision/geometry/warp.h"
#include "engine/vision/io/dataset.h"

namespace rir {
namespace {

struct Frame {
  cv::Mat color, depth_m, labels;
  Rigid3d world_from_camera;
  bool ok = false;
};

Camera SevenScenesCamera() {
  Camera camera;
  camera.fx = camera.fy = 585.0;
  camera.cx = 320.0;
  camera.cy = 240.0;
  return camera;
}

std::string DataDir() {
  const char* env = std::getenv("RIR_DATA_DIR");
  if (env != nullptr) return env;
#ifdef RIR_SOURCE_DIR
  return std::string(RIR_SOURCE_DIR) + "/../shared/data/real";
#else
  return "";
#endif
}

Frame ReadSevenScenes(int index) {
  char stem[64];
  std::snprintf(stem, sizeof(stem), "/frame-%06d", index);
  const std::string base = DataDir() + "/7scenes-redkitchen-a" + stem;
  Frame f;
  f.color = cv::imread(base + ".color.png", cv::IMREAD_COLOR);
  const cv::Mat mm = cv::imread(base + ".depth.png", cv::IMREAD_UNCHANGED);
  std::ifstream pose(base + ".pose.txt");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!(pose >> m(i / 4, i % 4))) return f;
  }
  if (f.color.empty() || mm.type() != CV_16UC1) return f;
  mm.convertTo(f.depth_m, CV_32F, 1e-3);
  // Synthetic labels (8 vertical bands) so that the label path is timed.
  f.labels.create(mm.size(), CV_32SC1);
  for (int v = 0; v < mm.rows; ++v)
    for (int u = 0; u < mm.cols; ++u) f.labels.at<int32_t>(v, u) = 1 + u / 80;
  f.world_from_camera = Rigid3d::FromMatrix(m);
  f.ok = true;
  return f;
}

const Frame& CachedFrame(int index) {
  static std::map<int, Frame> cache;
  auto it = cache.find(index);
  if (it == cache.end())
    it = cache.emplace(index, ReadSevenScenes(index)).first;
  return it->second;
}

// Frame 8 -> 20 of 7-Scenes with ground-truth poses: a real warp, timed
// with a caller-held workspace (as the nodes use it) and with the
// thread_local one. Its output is checked against a scalar implementation
// of warp.h's contract by vision_warp_equivalence_test.
enum class WarpImpl { kWorkspace, kThreadLocal };

void RunWarp(benchmark::State& state, WarpImpl impl, bool color_labels) {
  const Frame& src = CachedFrame(8);
  const Frame& dst = CachedFrame(20);
  if (!src.ok || !dst.ok) {
    state.SkipWithError("7-Scenes frames 8/20 not found under RIR_DATA_DIR");
    return;
  }
  const Camera camera = SevenScenesCamera();
  const cv::Mat color = color_labels ? src.color : cv::Mat();
  const cv::Mat labels = color_labels ? src.labels : cv::Mat();
  WarpWorkspace workspace;
  auto warp = [&](WarpImpl which, WarpResult* result) {
    if (which == WarpImpl::kWorkspace) {
      return WarpView(camera, src.world_from_camera, src.depth_m, color, labels,
                      camera, dst.world_from_camera, WarpOptions(), &workspace,
                      result);
    }
    return WarpView(camera, src.world_from_camera, src.depth_m, color, labels,
                    camera, dst.world_from_camera, WarpOptions(), result);
  };
  WarpResult result;
  for (auto _ : state) {
    const Status s = warp(impl, &result);
    benchmark::DoNotOptimize(result.num_valid);
    if (!s.ok()) state.SkipWithError(s.ToString().c_str());
  }
  state.counters["valid_px"] = result.num_valid;
}

void BM_WarpDepthColorLabels(benchmark::State& state) {
  RunWarp(state, WarpImpl::kWorkspace, true);
}
void BM_WarpDepthColorLabelsThreadLocal(benchmark::State& state) {
  RunWarp(state, WarpImpl::kThreadLocal, true);
}
void BM_WarpDepthOnly(benchmark::State& state) {
  RunWarp(state, WarpImpl::kWorkspace, false);
}
BENCHMARK(BM_WarpDepthColorLabels)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_WarpDepthColorLabelsThreadLocal)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_WarpDepthOnly)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// Reading one 7-Scenes frame through the dataset reader (colour PNG +
// 16-bit depth PNG -> BGR8 + float metres, pose), cycling over the clip, so
// that all five figures of issue 3 come from one binary (io_bench has the
// other formats).
void BM_ReadColorDepth(benchmark::State& state) {
  auto reader = OpenDataset(DataDir() + "/7scenes-redkitchen-a", {});
  if (!reader.ok()) {
    state.SkipWithError(reader.status().ToString().c_str());
    return;
  }
  int64_t i = 0;
  for (auto _ : state) {
    StatusOr<RigFrame> frame = (*reader)->ReadFrame(i);
    if (!frame.ok()) {
      state.SkipWithError(frame.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(frame->images[0].depth.data);
    i = (i + 1) % (*reader)->num_frames();
  }
}
BENCHMARK(BM_ReadColorDepth)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

void BM_SiftExtractLifted(benchmark::State& state) {
  const Frame& f = CachedFrame(8);
  if (!f.ok) {
    state.SkipWithError("7-Scenes frame 8 not found under RIR_DATA_DIR");
    return;
  }
  const Camera camera = SevenScenesCamera();
  size_t lifted = 0;
  for (auto _ : state) {
    StatusOr<LiftedFeatures> features =
        ExtractLiftedSift(camera, f.color, f.depth_m);
    lifted = features.ok() ? features->keypoints.size() : 0;
    benchmark::DoNotOptimize(lifted);
  }
  state.counters["lifted"] = static_cast<double>(lifted);
}
BENCHMARK(BM_SiftExtractLifted)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// 1000 real SIFT descriptors from each of frames 8 and 9 (all keypoints,
// the strongest 1000 kept).
bool RealDescriptors(cv::Mat* a, cv::Mat* b) {
  static cv::Mat da, db;
  if (da.empty()) {
    const Frame& fa = CachedFrame(8);
    const Frame& fb = CachedFrame(9);
    if (!fa.ok || !fb.ok) return false;
    SiftOptions options;
    options.max_features = 1400;  // some are dropped for lack of depth
    options.detect_on_valid_depth_only = false;
    options.max_relative_depth_spread = 1e9;  // keep every keypoint with depth
    const Camera camera = SevenScenesCamera();
    StatusOr<LiftedFeatures> la =
        ExtractLiftedSift(camera, fa.color, fa.depth_m, options);
    StatusOr<LiftedFeatures> lb =
        ExtractLiftedSift(camera, fb.color, fb.depth_m, options);
    if (!la.ok() || !lb.ok()) return false;
    if (la->descriptors.rows < 1000 || lb->descriptors.rows < 1000)
      return false;
    da = la->descriptors.rowRange(0, 1000).clone();
    db = lb->descriptors.rowRange(0, 1000).clone();
  }
  *a = da;
  *b = db;
  return true;
}

void BM_Match1000x1000(benchmark::State& state) {
  cv::Mat a, b;
  if (!RealDescriptors(&a, &b)) {
    state.SkipWithError("7-Scenes frames 8/9 not found under RIR_DATA_DIR");
    return;
  }
  MatchOptions options;
  options.method = state.range(0) == 0 ? MatchOptions::Method::kBruteForce
                                       : MatchOptions::Method::kFlann;
  size_t matches = 0;
  for (auto _ : state) {
    StatusOr<std::vector<cv::DMatch>> m = MatchDescriptors(a, b, options);
    matches = m.ok() ? m->size() : 0;
    benchmark::DoNotOptimize(matches);
  }
  state.SetLabel(state.range(0) == 0 ? "BFMatcher" : "FLANN");
  state.counters["query"] = a.rows;
  state.counters["train"] = b.rows;
  state.counters["matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_Match1000x1000)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// 1000 correspondences, 50 % outliers, 2 mm noise, 1 cm threshold.
void BM_Ransac1000HalfOutliers(benchmark::State& state) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> coord(-2.0, 2.0), unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.002);
  const Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(
                          0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                      Eigen::Vector3d(0.3, 0.1, -0.2));
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
    src.push_back(p);
    dst.push_back(
        unit(rng) < 0.5
            ? Eigen::Vector3d(coord(rng), coord(rng), coord(rng))
            : truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  RansacOptions options;
  options.max_error = 0.01;
  Rigid3dRansacResult result;
  for (auto _ : state) {
    result = EstimateRigid3dRansac(src, dst, options);
    benchmark::DoNotOptimize(result.report.support.num_inliers);
  }
  state.counters["trials"] = result.report.num_trials;
  state.counters["inliers"] =
      static_cast<double>(result.report.support.num_inliers);
}
BENCHMARK(BM_Ransac1000HalfOutliers)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
