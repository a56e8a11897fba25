// Building the background model from 640x480 views (BM_BuildRoom), and
// rendering it into a 640x480 view, one thread:
// projection of the leaves with a z-buffer (BackgroundRenderer) against one
// octomap castRay per pixel (RenderBackgroundByRayCast). The budget of testing:
// <= 10 ms per view.
//
// The model: the box room of background_test_scene.h at 2 cm, or a model on
// disk (e.g. the kitchen's, written by background_measure --bt):
//   build/engine/vision/background_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//   RIR_BACKGROUND_BT=/tmp/kitchen.bt RIR_BACKGROUND_POSES=... \
//       build/engine/vision/background_bench ...
// With a model on disk the views are the room-centre poses of
// RIR_BACKGROUND_EYE="x y z" (default 2 1.5 1.2) looking around.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <sstream>

#include "engine/vision/place/background_model.h"
#include "engine/vision/place/background_render.h"
#include "engine/vision/place/background_test_scene.h"

namespace rir {
namespace {

using namespace background_test;

const BackgroundModel& Model() {
  static const BackgroundModel model = [] {
    if (const char* bt = std::getenv("RIR_BACKGROUND_BT")) {
      std::string path(bt);
      StatusOr<BackgroundModel> m =
          LoadBackground(path, path.substr(0, path.size() - 3) + "_labels.bin");
      if (!m.ok()) {
        std::cerr << m.status().ToString() << "\n";
        std::exit(1);
      }
      return std::move(*m);
    }
    BackgroundOptions o;
    o.resolution_m = 0.02;
    o.pixel_stride = 2;
    o.max_range_m = 8;
    StatusOr<BackgroundBuilder> b =
        BackgroundBuilder::Create(o, TestInstances());
    const Camera cam = TestCamera();
    for (const Eigen::Vector3d& eye :
         {Eigen::Vector3d(1.3, 0.9, 1.4), Eigen::Vector3d(2.7, 2.2, 1.5)}) {
      for (int i = 0; i < 8; ++i) {
        for (double pitch : {-0.9, -0.3, 0.4}) {
          const Rigid3d pose = LookPose(eye, i * M_PI / 4, pitch);
          cv::Mat depth, labels, color;
          RenderRoom(cam, pose, true, &depth, &labels, &color);
          (void)b->Insert(cam, pose, depth, color, labels);
        }
      }
    }
    return b->Finish("background_bench");
  }();
  return model;
}

Eigen::Vector3d Eye() {
  Eigen::Vector3d eye(2.0, 1.5, 1.2);
  if (const char* e = std::getenv("RIR_BACKGROUND_EYE")) {
    std::istringstream(e) >> eye.x() >> eye.y() >> eye.z();
  }
  return eye;
}

// Argument 1: in-voxel hits first (the default); 0: the nearest splat wins.
void BM_RenderProjection(benchmark::State& state) {
  const BackgroundModel& model = Model();
  BackgroundRenderOptions options;
  options.clip_to_voxel = state.range(0) != 0;
  const BackgroundRenderer renderer(model, options);
  const Camera cam = TestCamera();
  BackgroundRender out;
  int i = 0;
  for (auto _ : state) {
    renderer.Render(cam, LookPose(Eye(), (i++ % 8) * M_PI / 4, -0.3), &out);
    benchmark::DoNotOptimize(out.depth.data);
  }
  state.counters["leaves"] = static_cast<double>(model.leaves().size());
}
BENCHMARK(BM_RenderProjection)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_RenderRayCast(benchmark::State& state) {
  const BackgroundModel& model = Model();
  const Camera cam = TestCamera();
  BackgroundRender out;
  int i = 0;
  for (auto _ : state) {
    RenderBackgroundByRayCast(
        model, cam, LookPose(Eye(), (i++ % 8) * M_PI / 4, -0.3), 10.0, &out);
    benchmark::DoNotOptimize(out.depth.data);
  }
}
BENCHMARK(BM_RenderRayCast)->Unit(benchmark::kMillisecond)->Iterations(4);

// Building: 24 of the box room's views (rendered once, outside the
// timing) inserted into a new builder and finished; items = images.
void BM_BuildRoom(benchmark::State& state) {
  struct Image {
    Rigid3d pose;
    cv::Mat depth, labels, color;
  };
  const Camera cam = TestCamera();
  std::vector<Image> images;
  int n = 0;
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(1.3, 0.9, 1.4), Eigen::Vector3d(2.7, 2.2, 1.5)}) {
    for (int i = 0; i < 8; ++i) {
      for (double pitch : {-0.9, -0.3, 0.4}) {
        if (++n % 2 != 0) continue;
        Image im;
        im.pose = LookPose(eye, i * M_PI / 4, pitch);
        RenderRoom(cam, im.pose, true, &im.depth, &im.labels, &im.color);
        images.push_back(std::move(im));
      }
    }
  }
  BackgroundOptions o;
  o.max_range_m = 8;
  for (auto _ : state) {
    StatusOr<BackgroundBuilder> b =
        BackgroundBuilder::Create(o, TestInstances());
    for (const Image& im : images) {
      (void)b->Insert(cam, im.pose, im.depth, im.color, im.labels);
    }
    BackgroundModel model = b->Finish("background_bench");
    benchmark::DoNotOptimize(model.leaves().data());
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<int64_t>(images.size()));
}
BENCHMARK(BM_BuildRoom)->Unit(benchmark::kMillisecond);

void BM_QueryPoint(benchmark::State& state) {
  const BackgroundModel& model = Model();
  const Eigen::Vector3d eye = Eye();
  int i = 0;
  for (auto _ : state) {
    const double a = (i++ % 1000) * 0.00628;
    benchmark::DoNotOptimize(model.Query(
        eye + Eigen::Vector3d(std::cos(a), std::sin(a), -0.5) * 1.2));
  }
}
BENCHMARK(BM_QueryPoint);

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
