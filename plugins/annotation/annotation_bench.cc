// Cost of the annotation stage.
//  - BM_Transfer/<method>/<scene>/<WxH>: one annotated view's labels into
//    one target image, the step propagation repeats per target and per
//    annotated view and association per pair of annotated views:
//    `lookup` (LookUpLabels, the default) against `splat` (SplatLabels,
//    the forward warp: the baseline, run in the same process on the
//    same pair), `lookup_given_normals` (the target's normals computed
//    beforehand, as callers with many sources per target do), `pixels`
//    (LookUpSourcePixels, the test phase's lookup: seen, label, colour and
//    seen-through per pixel), `pixels_no_facing` (the same without the
//    facing test: its cost with the normals computed in the call) and
//    `normals` (SurfaceNormals of the target alone). Scenes
//    (label_transfer_scenes.h): a ray-cast room at 320x240 and 640x480
//    (always), the real APC views 0 -> 1 (640x480, RIR_DATA_DIR), and simulator
//    renders named by RIR_ANNOT_BENCH_SEQS (comma-separated rig sequences, e.g.
//    `rir sim office --phase train
//    --resolution 320x240 --out O320`). Counter `labelled`: fraction of the
//    target's pixels that got a label.
//  - BM_SelectViewsApc, BM_PropagateApcPerTarget: the nodes on the real APC
//    scene (10 views, 640 x 480): SelectViews over all views, and
//    PropagateLabels from two annotated views into the eight others. Need
//    RIR_DATA_DIR; skip otherwise.
//
//   RIR_PLUGIN_PATH=build/plugins RIR_DATA_DIR=../shared/data/real \
//     build/plugins/annotation/annotation_bench --benchmark_repetitions=5 \
//     --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/geometry/surface_normals.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/labels/label_lookup.h"
#include "plugins/annotation/label_transfer_scenes.h"

namespace rir {
namespace {

struct Scene {
  Rig rig;
  InstanceTable truth;
  std::vector<RigFrame> frames;
  bool ok = false;
};

const Scene& Apc() {
  static const Scene scene = [] {
    Scene s;
    const char* dir = std::getenv("RIR_DATA_DIR");
    if (dir == nullptr) return s;
    const std::string path =
        std::string(dir) + "/apc2016-shelf-scene0000/scene-0000";
    StatusOr<std::unique_ptr<DatasetReader>> reader = OpenDataset(path, {});
    if (!reader.ok()) return s;
    s.rig = (*reader)->rig();
    s.truth = *(*reader)->instances();
    for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
      StatusOr<RigFrame> f = (*reader)->ReadFrame(i);
      if (!f.ok()) return s;
      s.frames.push_back(*f);
    }
    s.ok =
        PluginLoader::Global().Load("annotation", NodeRegistry::Global()).ok();
    return s;
  }();
  return scene;
}

void Feed(const Scene& s, NodeRunner& runner) {
  for (const RigFrame& f : s.frames) {
    runner.AddInput("FRAMES", Packet::Make(f, f.tick, f.timestamp_s));
  }
  runner.SetSide("RIG", Packet::Make(s.rig));
}

void BM_SelectViewsApc(benchmark::State& state) {
  const Scene& s = Apc();
  if (!s.ok) return state.SkipWithError("no APC scene or plugin");
  for (auto _ : state) {
    NodeRunner runner("type: annotation/SelectViews");
    Feed(s, runner);
    if (!runner.Run().ok()) return state.SkipWithError("run failed");
  }
  state.counters["images"] = static_cast<double>(s.frames.size());
}
BENCHMARK(BM_SelectViewsApc)->Unit(benchmark::kMillisecond);

void BM_PropagateApcPerTarget(benchmark::State& state) {
  const Scene& s = Apc();
  if (!s.ok) return state.SkipWithError("no APC scene or plugin");
  // Annotated views 0 and 5 from ground truth, through the real nodes.
  NodeRunner annotate(
      "type: annotation/SimulatedAnnotator\nparams: {ticks: [0, 5]}");
  Feed(s, annotate);
  annotate.SetSide("TRUTH", Packet::Make(s.truth));
  if (!annotate.Run().ok()) return state.SkipWithError("annotate failed");
  NodeRunner associate("type: annotation/AssociateInstances");
  Feed(s, associate);
  associate.SetSide("ANNOTATIONS", annotate.Outputs("ANNOTATIONS").at(0));
  if (!associate.Run().ok()) return state.SkipWithError("associate failed");
  const Packet labels = associate.Outputs("LABELS").at(0);
  int64_t targets = 0;
  for (auto _ : state) {
    NodeRunner runner(
        "type: annotation/PropagateLabels\nparams: {include_annotated: "
        "false}");
    Feed(s, runner);
    runner.SetSide("LABELS", labels);
    if (!runner.Run().ok()) return state.SkipWithError("run failed");
    targets += static_cast<int64_t>(s.frames.size()) - 2;
  }
  // items/s = target images per second.
  state.SetItemsProcessed(targets);
}
BENCHMARK(BM_PropagateApcPerTarget)->Unit(benchmark::kMillisecond);

enum class Method {
  kSplat,
  kLookup,
  kLookupGivenNormals,
  kSourcePixels,
  kSourcePixelsNoFacing,
  kNormals
};

void BM_Transfer(benchmark::State& state, const annotation::TransferPair* pair,
                 Method method) {
  const LookupView from = pair->Source();
  LookupView to = pair->Target();
  if (method == Method::kLookupGivenNormals) {
    to.normals = SurfaceNormals(*to.camera, to.depth_m);
  }
  if (method == Method::kNormals) {
    for (auto _ : state) {
      cv::Mat n = SurfaceNormals(*to.camera, to.depth_m);
      benchmark::DoNotOptimize(n.data);
    }
    state.SetItemsProcessed(state.iterations());
    return;
  }
  const LookupOptions options;
  const bool lookup =
      method == Method::kLookup || method == Method::kLookupGivenNormals;
  WarpResult warped;
  cv::Mat out;
  SourcePixels pixels;
  int64_t labelled = 0;
  for (auto _ : state) {
    StatusOr<int64_t> n =
        lookup ? LookUpLabels(from, to, options, &out)
        : method == Method::kSplat
            ? SplatLabels(from, to, options, &warped, &out)
            : LookUpSourcePixels(
                  from, to,
                  DepthTolerance{options.max_relative_depth_diff, 0.0,
                                 method == Method::kSourcePixels},
                  &pixels);
    if (!n.ok()) return state.SkipWithError(n.status().ToString().c_str());
    labelled = *n;
    benchmark::DoNotOptimize(out.data);
    benchmark::DoNotOptimize(pixels.seen.data);
  }
  state.SetItemsProcessed(state.iterations());  // target images per second
  state.counters["labelled"] =
      static_cast<double>(labelled) / (to.depth_m.rows * to.depth_m.cols);
}

// The scenes live as long as the process: the benchmarks point into them.
void RegisterTransferBenchmarks() {
  static std::vector<annotation::TransferPair> pairs;
  std::vector<std::string> errors;
  pairs = annotation::TransferPairs(&errors);
  for (const std::string& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
  for (const annotation::TransferPair& pair : pairs) {
    for (const auto& [method, label] :
         {std::pair{Method::kSplat, "splat/"},
          std::pair{Method::kLookup, "lookup/"},
          std::pair{Method::kLookupGivenNormals, "lookup_given_normals/"},
          std::pair{Method::kSourcePixels, "pixels/"},
          std::pair{Method::kSourcePixelsNoFacing, "pixels_no_facing/"},
          std::pair{Method::kNormals, "normals/"}}) {
      const std::string name = std::string("BM_Transfer/") + label + pair.name;
      benchmark::RegisterBenchmark(name.c_str(), BM_Transfer, &pair, method)
          ->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace
}  // namespace rir

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  rir::RegisterTransferBenchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
