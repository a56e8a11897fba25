// Keyframes of the simulator's places, measured on their test phase.
//  - BM_KeyframeCoverage/<place>: selects keyframes on PLACE-train (ground-
//    truth poses and labels standing in for SfM and propagation: no trained
//    place needed), writes and reloads keyframes/, builds the KeyframeIndex
//    and, for every test frame of PLACE-test (true poses), every
//    `RIR_KF_PIXEL_STRIDE`-th pixel (default 4) per axis with valid depth:
//    is its 3D point seen by at least one keyframe image the index returns
//    for that view (projects inside it, in its depth range, the keyframe's
//    depth agreeing within max(3 cm, 3 % of the depth))? Counters:
//    keyframes, candidate_frames, surface_coverage (of the training
//    surface), test_pixels, seen_share (goal >= 0.99), overlaps_per_query.
//    One iteration (it is a measurement, not a timing).
//  - BM_OverlapQuery/<place>: KeyframeIndex::Query over the test views
//    (goal <= 1 ms); report the median of repetitions.
// Places: RIR_KF_PLACES (comma-separated, default "kitchen,office") under
// RIR_SIM_DIR (default /work/pm/sim); a place whose train or test folder is
// missing or unfinished is skipped with the reason.
//
//   RIR_SIM_DIR=/work/pm/sim build/engine/vision/keyframes_bench
// (the coverage runs once, the query five times: median reported)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/place/keyframe_index.h"
#include "engine/vision/place/keyframes.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

std::string Env(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

bool Complete(const std::string& dir) {
  return fs::exists(dir + "/frames.txt");
}

struct Prepared {
  std::string error;  // non-empty: skip with this reason
  KeyframeSelection selection;
  KeyframeSet set;
  std::unique_ptr<KeyframeIndex> index;
  std::shared_ptr<const DatasetReader> test;
};

StatusOr<FrameViews> GroundTruthViews(const std::string& dir) {
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                       OpenDataset(dir, DatasetOptions{}));
  std::shared_ptr<const DatasetReader> shared(std::move(reader));
  FrameViews views;
  views.rig = shared->rig();
  views.sequence = MakeDatasetSequence(shared, DatasetOptions{});
  for (const Camera& c : views.rig.cameras) views.camera_names.push_back(c.name);
  views.num_frames = views.sequence->size();
  for (int64_t i = 0; i < views.sequence->size(); ++i) {
    for (size_t c = 0; c < views.rig.cameras.size(); ++c) {
      std::optional<Rigid3d> pose =
          views.sequence->world_from_camera(i, static_cast<int>(c));
      if (!pose) continue;
      View v;
      v.key = ImageKey{views.sequence->tick(i), static_cast<int>(c)};
      v.camera = &views.rig.cameras[c];
      v.world_from_camera = *pose;
      v.index = i;
      views.views.push_back(v);
    }
  }
  return views;
}

Prepared& Prepare(const std::string& place) {
  static std::map<std::string, Prepared> cache;
  auto it = cache.find(place);
  if (it != cache.end()) return it->second;
  Prepared& p = cache[place];
  const std::string root = Env("RIR_SIM_DIR", "/work/pm/sim");
  const std::string train = root + "/" + place + "-train";
  const std::string test = root + "/" + place + "-test";
  if (!Complete(train) || !Complete(test)) {
    p.error = place + ": " + train + " or " + test + " missing or unfinished";
    return p;
  }
  StatusOr<FrameViews> views = GroundTruthViews(train);
  if (!views.ok()) return p.error = views.status().ToString(), p;
  const KeyframeSelectionOptions options;
  StatusOr<KeyframeSelection> sel = SelectKeyframes(*views, options);
  if (!sel.ok()) return p.error = sel.status().ToString(), p;
  p.selection = *sel;
  const std::string out =
      (fs::temp_directory_path() / ("rir_keyframes_bench_" + place)).string();
  StatusOr<KeyframeWriteStats> written = WriteKeyframes(
      out, *views, *sel, nullptr, options, "keyframes_bench", true);
  if (!written.ok()) return p.error = written.status().ToString(), p;
  StatusOr<KeyframeSet> set = LoadKeyframes(out);
  if (!set.ok()) return p.error = set.status().ToString(), p;
  p.set = std::move(set).value();
  StatusOr<KeyframeIndex> index = KeyframeIndex::Build(p.set);
  if (!index.ok()) return p.error = index.status().ToString(), p;
  p.index = std::make_unique<KeyframeIndex>(std::move(index).value());
  DatasetOptions no_labels;
  no_labels.labels = false;
  StatusOr<std::unique_ptr<DatasetReader>> reader = OpenDataset(test, no_labels);
  if (!reader.ok()) return p.error = reader.status().ToString(), p;
  p.test = std::move(reader).value();
  std::fprintf(stderr, "%s: %zu keyframes of %lld frames, coverage %.4f -> %s\n",
               place.c_str(), sel->frames.size(),
               static_cast<long long>(sel->candidate_frames), sel->coverage(),
               out.c_str());
  return p;
}

// Is world point `x` seen by keyframe image (frame, camera)?
bool Sees(const KeyframeSet& set, size_t frame, size_t camera,
          const Rigid3d& camera_from_world, const Eigen::Vector3d& x) {
  const Camera& cam = set.rig.cameras[camera];
  const Eigen::Vector3d p = camera_from_world * x;
  const double z = p.z();
  if (!(z >= cam.depth_min_m && z <= cam.depth_max_m)) return false;
  const int col = static_cast<int>(std::lround(cam.fx * p.x() / z + cam.cx));
  const int row = static_cast<int>(std::lround(cam.fy * p.y() / z + cam.cy));
  if (col < 0 || row < 0 || col >= cam.width || row >= cam.height) return false;
  const float d = set.frames[frame].images[camera].depth.at<float>(row, col);
  return d > 0 && std::abs(d - z) <= std::max(0.03, 0.03 * z);
}

void BM_KeyframeCoverage(benchmark::State& state, const std::string& place) {
  Prepared& p = Prepare(place);
  if (!p.error.empty()) return state.SkipWithError(p.error.c_str());
  const int stride = std::stoi(Env("RIR_KF_PIXEL_STRIDE", "4"));
  int64_t valid = 0, seen = 0, queries = 0, overlaps = 0;
  for (auto _ : state) {
    valid = seen = queries = overlaps = 0;
    std::vector<Rigid3d> from_world;  // per keyframe image
    for (size_t f = 0; f < p.set.frames.size(); ++f) {
      for (size_t c = 0; c < p.set.rig.cameras.size(); ++c) {
        from_world.push_back(p.set.WorldFromCamera(f, c).Inverse());
      }
    }
    const size_t num_cams = p.set.rig.cameras.size();
    for (int64_t i = 0; i < p.test->num_frames(); ++i) {
      StatusOr<RigFrame> frame = p.test->ReadFrame(i);
      if (!frame.ok()) return state.SkipWithError(frame.status().ToString().c_str());
      for (size_t c = 0; c < frame->images.size(); ++c) {
        std::optional<Rigid3d> pose = WorldFromCamera(*frame, p.test->rig(), static_cast<int>(c));
        if (!pose) continue;
        const Camera& cam = p.test->rig().cameras[c];
        const std::vector<KeyframeOverlap> hits = p.index->Query(cam, *pose);
        ++queries;
        overlaps += static_cast<int64_t>(hits.size());
        const cv::Mat& depth = frame->images[c].depth;
        for (int r = 0; r < depth.rows; r += stride) {
          for (int col = 0; col < depth.cols; col += stride) {
            const double z = depth.at<float>(r, col);
            if (!(z >= cam.depth_min_m && z <= cam.depth_max_m)) continue;
            ++valid;
            const Eigen::Vector3d x =
                *pose * Eigen::Vector3d(z * (col - cam.cx) / cam.fx,
                                        z * (r - cam.cy) / cam.fy, z);
            for (const KeyframeOverlap& h : hits) {
              if (Sees(p.set, h.frame, h.camera,
                       from_world[h.frame * num_cams + h.camera], x)) {
                ++seen;
                break;
              }
            }
          }
        }
      }
    }
  }
  state.counters["keyframes"] = static_cast<double>(p.set.frames.size());
  state.counters["candidate_frames"] =
      static_cast<double>(p.selection.candidate_frames);
  state.counters["surface_coverage"] = p.selection.coverage();
  state.counters["index_voxels"] = static_cast<double>(p.index->num_voxels());
  state.counters["test_pixels"] = static_cast<double>(valid);
  state.counters["seen_share"] =
      valid > 0 ? static_cast<double>(seen) / static_cast<double>(valid) : 0;
  state.counters["overlaps_per_query"] =
      queries > 0 ? static_cast<double>(overlaps) / queries : 0;
}

void BM_OverlapQuery(benchmark::State& state, const std::string& place) {
  Prepared& p = Prepare(place);
  if (!p.error.empty()) return state.SkipWithError(p.error.c_str());
  std::vector<std::pair<int, Rigid3d>> views;  // (camera, pose)
  for (int64_t i = 0; i < p.test->num_frames(); ++i) {
    std::optional<Rigid3d> base = p.test->world_from_base(i);
    if (!base) continue;
    for (size_t c = 0; c < p.test->rig().cameras.size(); ++c) {
      views.emplace_back(static_cast<int>(c),
                         *base * p.test->rig().cameras[c].base_from_camera);
    }
  }
  if (views.empty()) return state.SkipWithError("no test poses");
  size_t k = 0;
  for (auto _ : state) {
    const auto& [c, pose] = views[k++ % views.size()];
    benchmark::DoNotOptimize(p.index->Query(p.test->rig().cameras[c], pose));
  }
}

const bool registered = [] {
  std::stringstream places(Env("RIR_KF_PLACES", "kitchen,office"));
  std::string place;
  while (std::getline(places, place, ',')) {
    benchmark::RegisterBenchmark(("BM_KeyframeCoverage/" + place).c_str(),
                                 BM_KeyframeCoverage, place)
        ->Iterations(1)
        ->Repetitions(1)
        ->Unit(benchmark::kSecond);
    benchmark::RegisterBenchmark(("BM_OverlapQuery/" + place).c_str(),
                                 BM_OverlapQuery, place)
        ->Repetitions(5)
        ->ComputeStatistics("median_of_5", [](const std::vector<double>& v) {
          std::vector<double> s = v;
          std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
          return s[s.size() / 2];
        })
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
