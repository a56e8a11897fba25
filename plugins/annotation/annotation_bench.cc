// Cost of the annotation stage on the real APC scene (10 views, 640 x 480):
// SelectViews over all views, and PropagateLabels from two annotated views
// into the eight others (the time per target image is what a place of
// thousands of frames multiplies). Needs RIR_DATA_DIR; skips otherwise.
//
//   RIR_PLUGIN_PATH=build/plugins RIR_DATA_DIR=../shared/data/real \
//     build/plugins/annotation/annotation_bench

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/annotation_types.h"
#include "engine/vision/dataset.h"
#include "engine/vision/labelme.h"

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

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
