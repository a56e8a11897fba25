// Reading one 640x480 RGB-D frame (colour PNG + 16-bit depth PNG -> BGR8 +
// float metres), per format, on the real samples in RIR_DATA_DIR; plus the
// rig sequence writer per frame.
//
//   RIR_DATA_DIR=../shared/data/real ./io_bench
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/rig_sequence_writer.h"

namespace rir {
namespace {

std::string DataPath(const char* sub) {
  const char* dir = std::getenv("RIR_DATA_DIR");
  return std::string(dir ? dir : "../shared/data/real") + "/" + sub;
}

void BM_ReadFrame(benchmark::State& state, const char* sub) {
  auto reader = OpenDataset(DataPath(sub), {});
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
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_ReadFrame, seven_scenes, "7scenes-redkitchen-a")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadFrame, apc_with_labels,
                  "apc2016-shelf-scene0000/scene-0000")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadFrame, icl_jpeg, "icl-nuim-livingroom1-open3d")
    ->Unit(benchmark::kMillisecond);

void BM_ReadDepthOnly(benchmark::State& state) {
  const std::string path =
      DataPath("7scenes-redkitchen-a/frame-000008.depth.png");
  for (auto _ : state) {
    StatusOr<cv::Mat> d = ReadDepthImage(path, 1000.0, {640, 480}, 65535);
    if (!d.ok()) {
      state.SkipWithError(d.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(d->data);
  }
}
BENCHMARK(BM_ReadDepthOnly)->Unit(benchmark::kMillisecond);

void BM_WriteRigSequenceFrame(benchmark::State& state) {
  auto reader = OpenDataset(DataPath("7scenes-redkitchen-a"), {});
  if (!reader.ok()) {
    state.SkipWithError(reader.status().ToString().c_str());
    return;
  }
  const RigFrame frame = (*reader)->ReadFrame(0).value();
  const std::string dir =
      (std::filesystem::temp_directory_path() / "rir_io_bench_seq").string();
  RigSequenceWriterOptions options;
  options.overwrite = true;
  auto writer =
      RigSequenceWriter::Create(dir, (*reader)->rig(), std::nullopt, options);
  if (!writer.ok()) {
    state.SkipWithError(writer.status().ToString().c_str());
    return;
  }
  RigFrame f = frame;
  for (auto _ : state) {
    f.timestamp_s += 1.0;
    Status s = (*writer)->Write(f);
    if (!s.ok()) {
      state.SkipWithError(s.ToString().c_str());
      return;
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}
BENCHMARK(BM_WriteRigSequenceFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
