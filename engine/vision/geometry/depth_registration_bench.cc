// Registration of a raw Kinect v1 depth image to its colour camera
// (RegisterDepthToColor, the cost the frame-folder reader adds to every
// 7-Scenes frame), and the colour undistortion remap the reader adds when a
// folder has lens distortion. Real 7-Scenes depth from $RIR_DATA_DIR; a
// missing file is reported as an error instead of timing something else.
//
//   depth_registration_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only
//
// CPU time is the whole process's (MeasureProcessCPUTime).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "engine/vision/geometry/depth_registration.h"
#include "engine/vision/calibration/frame_folder_calibration.h"
#include "engine/vision/io/image_io.h"

namespace rir {
namespace {

std::string SevenScenes() {
  const char* env = std::getenv("RIR_DATA_DIR");
  std::string dir = env ? env : "";
#ifdef RIR_SOURCE_DIR
  if (dir.empty()) dir = std::string(RIR_SOURCE_DIR) + "/../shared/data/real";
#endif
  return dir + "/7scenes-redkitchen-a/frame-000008";
}

Camera FromK(const Eigen::Matrix3d& k) {
  Camera c;
  c.fx = k(0, 0);
  c.fy = k(1, 1);
  c.cx = k(0, 2);
  c.cy = k(1, 2);
  return c;
}

void BM_RegisterKinectV1Depth(benchmark::State& state) {
  auto depth = ReadDepthImage(SevenScenes() + ".depth.png", 1000.0,
                              ImageSize{640, 480}, 65535);
  if (!depth.ok()) {
    state.SkipWithError(depth.status().ToString().c_str());
    return;
  }
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = k(1, 1) = 585;
  k(0, 2) = 320;
  k(1, 2) = 240;
  const FrameFolderCalibration c = KinectV1RawCalibration(k);
  const Camera depth_camera = FromK(*c.depth_k),
               color_camera = FromK(c.color_k);
  for (auto _ : state) {
    auto registered = RegisterDepthToColor(depth_camera, *depth, color_camera,
                                           c.color_from_depth);
    benchmark::DoNotOptimize(registered);
  }
}
BENCHMARK(BM_RegisterKinectV1Depth)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

void BM_UndistortKinectV1Color(benchmark::State& state) {
  const cv::Mat color = cv::imread(SevenScenes() + ".color.png");
  if (color.empty()) {
    state.SkipWithError((SevenScenes() + ".color.png: cannot read").c_str());
    return;
  }
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << 525, 0, 320, 0, 525, 240, 0, 0, 1);
  cv::Mat map_x, map_y, out;
  cv::initUndistortRectifyMap(
      k, std::vector<double>{kKinectV1LensK1, 0, 0, 0, 0}, cv::Mat(), k,
      color.size(), CV_32FC1, map_x, map_y);
  for (auto _ : state) {
    cv::remap(color, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_UndistortKinectV1Color)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
