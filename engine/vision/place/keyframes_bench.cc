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
//    With RIR_KF_MISS_DIR set, every RIR_KF_MISS_STRIDE-th test frame
//    (default 50) of the default target is written there as
//    <place>_<frame>_<camera>.png: the test colour, static pixels seen
//    dimmed, missed ones painted by reason (red: the keyframe surface is
//    farther, yellow: nearer, blue: outside every keyframe or invalid).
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
#include <opencv2/imgcodecs.hpp>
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

struct Measured {  // one coverage target's keyframes on the test phase
  double target = 0;
  size_t keyframes = 0;
  double surface_coverage = 0;
  // Test pixels by their true kind: unmovable structure, movable objects
  // that stayed where training saw them, moved or new objects (training
  // cannot have seen them where they are now), unlabelled.
  int64_t pixels[4] = {0, 0, 0, 0}, seen[4] = {0, 0, 0, 0};
  // Static (kinds 0 and 1) pixels no returned keyframe sees, by reason:
  // outside every returned image (or its depth range), the keyframe's depth
  // invalid there, nearer (occluded), farther (the keyframe looks past it);
  // and those seen by a keyframe image the index did not return; and those
  // the keyframes see at twice the depth tolerance.
  int64_t outside = 0, invalid = 0, nearer = 0, farther = 0, index_miss = 0,
          seen_tol2 = 0;
  // Static pixels seen when any keyframe pixel within 1 px of the
  // projection (3 x 3) has the depth: the point lands anywhere in its pixel
  // and at grazing angles or depth edges the nearest pixel's depth differs.
  int64_t seen_3x3 = 0;
  int64_t queries = 0, overlaps = 0;
};

struct Prepared {
  std::string error;            // non-empty: skip with this reason
  KeyframeSelection selection;  // at the highest target
  std::vector<Measured> measured;
  // For the overlap query: the keyframes of the default target.
  std::unique_ptr<KeyframeIndex> index;
  std::shared_ptr<const DatasetReader> test;
};

StatusOr<FrameViews> GroundTruthViews(const std::string& dir, int64_t stride) {
  DatasetOptions opts;
  opts.labels = false;  // selection reads depth only
  opts.stride = stride;
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                       OpenDataset(dir, opts));
  std::shared_ptr<const DatasetReader> shared(std::move(reader));
  FrameViews views;
  // The true rig: the keyframes written from these views carry it, as a
  // trained place carries the rig SfM calibrated (the nominal rig is off by
  // the simulated mounting error, about a degree: at 3 m several
  // centimetres, which fails the depth test on every surface a keyframe
  // sees obliquely).
  views.rig = shared->true_rig();
  views.sequence = MakeDatasetSequence(shared, opts);
  for (const Camera& c : views.rig.cameras)
    views.camera_names.push_back(c.name);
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

std::vector<double> Targets() {
  std::vector<double> out;
  std::stringstream in(Env("RIR_KF_TARGETS", "0.99,0.995,0.999"));
  std::string t;
  while (std::getline(in, t, ',')) out.push_back(std::stod(t));
  std::sort(out.begin(), out.end());
  return out;
}

// The greedy picks up to `target`: a prefix of the picks of a higher target
// (the greedy order does not depend on where it stops).
KeyframeSelection Prefix(const KeyframeSelection& sel, double target) {
  const int64_t enough = static_cast<int64_t>(
      std::ceil(target * static_cast<double>(sel.coverable_voxels)));
  KeyframeSelection out = sel;
  size_t n = 0;
  while (n < sel.frames.size() && (n == 0 || sel.covered_after[n - 1] < enough))
    ++n;
  out.frames.resize(n);
  out.ticks.resize(n);
  out.covered_after.resize(n);
  return out;
}

// |keyframe depth - z| / tolerance(z) of world point x in keyframe image
// (frame, camera): < 0 when x is outside the image or its depth range,
// -1 - ... (NaN-free) codes: -1 outside, -2 invalid keyframe depth. The
// sign of `nearer` says whether the keyframe's surface is in front.
double DepthRatio(const KeyframeSet& set, const std::vector<cv::Mat>& depths,
                  size_t frame, size_t camera, const Rigid3d& camera_from_world,
                  const Eigen::Vector3d& x, bool* nearer, int window = 0) {
  const Camera& cam = set.rig.cameras[camera];
  const Eigen::Vector3d p = camera_from_world * x;
  const double z = p.z();
  if (!(z >= cam.depth_min_m && z <= cam.depth_max_m)) return -1;
  const int col = static_cast<int>(std::lround(cam.fx * p.x() / z + cam.cx));
  const int row = static_cast<int>(std::lround(cam.fy * p.y() / z + cam.cy));
  if (col < 0 || row < 0 || col >= cam.width || row >= cam.height) return -1;
  const cv::Mat& depth = depths[frame * set.rig.cameras.size() + camera];
  if (window > 0) {  // the best pixel of the window
    double best = -2;
    for (int dr = -window; dr <= window; ++dr) {
      for (int dc = -window; dc <= window; ++dc) {
        const int r = row + dr, c = col + dc;
        if (r < 0 || c < 0 || r >= depth.rows || c >= depth.cols) continue;
        const float d = depth.at<float>(r, c);
        if (!(d > 0)) continue;
        const double ratio = std::abs(d - z) / std::max(0.03, 0.03 * z);
        if (best < 0 || ratio < best) best = ratio, *nearer = d < z;
      }
    }
    return best;
  }
  const float d = depth.at<float>(row, col);
  if (!(d > 0)) return -2;
  *nearer = d < z;
  // The tolerance of the selection's visibility test (3 cm, 3 % of depth).
  return std::abs(d - z) / std::max(0.03, 0.03 * z);
}

Status Measure(const std::string& place, const FrameViews& views,
               const KeyframeSelection& full, const DatasetReader& test,
               double target, Measured* m,
               std::unique_ptr<KeyframeIndex>* keep) {
  KeyframeSelectionOptions options;
  options.coverage_target = target;
  const KeyframeSelection sel = Prefix(full, target);
  m->target = target;
  m->keyframes = sel.frames.size();
  m->surface_coverage = sel.coverage();
  const std::string out =
      (fs::temp_directory_path() / ("rir_keyframes_bench_" + place)).string();
  RIR_ASSIGN_OR_RETURN(KeyframeWriteStats written,
                       WriteKeyframes(out, views, sel, nullptr, options,
                                      "keyframes_bench", true));
  (void)written;
  RIR_ASSIGN_OR_RETURN(KeyframeSet set, LoadKeyframes(out));
  RIR_ASSIGN_OR_RETURN(KeyframeIndex built, KeyframeIndex::Build(set));
  *keep = std::make_unique<KeyframeIndex>(std::move(built));
  const KeyframeIndex& index = **keep;
  const int stride = std::stoi(Env("RIR_KF_PIXEL_STRIDE", "4"));
  const std::string miss_dir = Env("RIR_KF_MISS_DIR", "");
  const int64_t miss_stride = std::stoll(Env("RIR_KF_MISS_STRIDE", "50"));
  const InstanceTable table = test.instances().value_or(InstanceTable{});
  std::vector<Rigid3d> from_world;  // per keyframe image
  std::vector<cv::Mat> depths;      // per keyframe image
  const size_t num_cams = set.rig.cameras.size();
  for (size_t f = 0; f < set.frames.size(); ++f) {
    RIR_ASSIGN_OR_RETURN(std::shared_ptr<const KeyframeImages> k,
                         set.Images(f));
    for (const RgbdImage& image : k->images) depths.push_back(image.depth);
    for (size_t c = 0; c < num_cams; ++c) {
      from_world.push_back(set.WorldFromCamera(f, c).Inverse());
    }
  }
  for (int64_t i = 0; i < test.num_frames(); ++i) {
    RIR_ASSIGN_OR_RETURN(RigFrame frame, test.ReadFrame(i));
    for (size_t c = 0; c < frame.images.size(); ++c) {
      std::optional<Rigid3d> pose =
          WorldFromCamera(frame, test.rig(), static_cast<int>(c));
      if (!pose) continue;
      const Camera& cam = test.rig().cameras[c];
      const std::vector<KeyframeOverlap> hits = index.Query(cam, *pose);
      ++m->queries;
      m->overlaps += static_cast<int64_t>(hits.size());
      const cv::Mat& depth = frame.images[c].depth;
      cv::Mat miss;  // the miss picture of this view, if asked for
      if (!miss_dir.empty() && i % miss_stride == 0 &&
          target == KeyframeSelectionOptions{}.coverage_target) {
        miss = frame.images[c].color * 0.5;
      }
      const auto paint = [&](int r, int col, const cv::Vec3b& bgr) {
        if (miss.empty()) return;
        miss(cv::Rect(col, r, std::min(stride, miss.cols - col),
                      std::min(stride, miss.rows - r)))
            .setTo(cv::Scalar(bgr[0], bgr[1], bgr[2]));
      };
      const cv::Mat* labels = c < frame.labels.size() && frame.labels[c]
                                  ? &frame.labels[c]->ids
                                  : nullptr;
      for (int r = 0; r < depth.rows; r += stride) {
        for (int col = 0; col < depth.cols; col += stride) {
          const double z = depth.at<float>(r, col);
          if (!(z >= cam.depth_min_m && z <= cam.depth_max_m)) continue;
          int kind = 3;
          if (labels != nullptr) {
            const InstanceInfo* info = table.Find(labels->at<int32_t>(r, col));
            if (info != nullptr) {
              kind = !info->movable                                     ? 0
                     : info->status == "moved" || info->status == "new" ? 2
                                                                        : 1;
            }
          }
          ++m->pixels[kind];
          const Eigen::Vector3d x =
              *pose * Eigen::Vector3d(z * (col - cam.cx) / cam.fx,
                                      z * (r - cam.cy) / cam.fy, z);
          bool any_in = false, any_valid = false, any_nearer = false;
          double best = 1e9;
          for (const KeyframeOverlap& h : hits) {
            bool nearer = false;
            const double ratio = DepthRatio(
                set, depths, h.frame, h.camera,
                from_world[h.frame * num_cams + h.camera], x, &nearer);
            if (ratio == -1) continue;
            any_in = true;
            if (ratio == -2) continue;
            any_valid = true;
            if (ratio <= 1.0) {
              best = ratio;
              break;
            }
            if (ratio < best) best = ratio, any_nearer = nearer;
          }
          if (best <= 1.0) {
            ++m->seen[kind];
            continue;
          }
          if (kind > 1) continue;
          paint(r, col,
                !any_in || !any_valid ? cv::Vec3b(255, 0, 0)
                : any_nearer          ? cv::Vec3b(0, 255, 255)
                                      : cv::Vec3b(0, 0, 255));
          m->seen_tol2 += best <= 2.0;
          for (const KeyframeOverlap& h : hits) {
            bool nearer = false;
            const double ratio = DepthRatio(
                set, depths, h.frame, h.camera,
                from_world[h.frame * num_cams + h.camera], x, &nearer, 1);
            if (ratio >= 0 && ratio <= 1.0) {
              ++m->seen_3x3;
              break;
            }
          }
          if (!any_in)
            ++m->outside;
          else if (!any_valid)
            ++m->invalid;
          else if (any_nearer)
            ++m->nearer;
          else
            ++m->farther;
          for (size_t k = 0; k < from_world.size(); ++k) {  // index misses
            bool nearer = false;
            const double ratio =
                DepthRatio(set, depths, k / num_cams, k % num_cams,
                           from_world[k], x, &nearer);
            if (ratio >= 0 && ratio <= 1.0) {
              ++m->index_miss;
              break;
            }
          }
        }
      }
      if (!miss.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, "_%06lld_%zu.png",
                      static_cast<long long>(i), c);
        cv::imwrite(miss_dir + "/" + place + name, miss);
      }
    }
  }
  return Status::Ok();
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
  StatusOr<FrameViews> views = GroundTruthViews(train, 1);
  if (!views.ok()) return p.error = views.status().ToString(), p;
  const std::vector<double> targets = Targets();
  KeyframeSelectionOptions options;
  options.coverage_target = targets.back();
  StatusOr<KeyframeSelection> sel = SelectKeyframes(*views, options);
  if (!sel.ok()) return p.error = sel.status().ToString(), p;
  p.selection = *sel;
  std::fprintf(stderr,
               "%s: selection read wait %.1f s, surface %.1f s, seen sets "
               "%.1f s, greedy %.2f s\n",
               place.c_str(), sel->read_s, sel->surface_s, sel->visible_s,
               sel->greedy_s);
  StatusOr<std::unique_ptr<DatasetReader>> reader =
      OpenDataset(test, DatasetOptions{});
  if (!reader.ok()) return p.error = reader.status().ToString(), p;
  p.test = std::move(reader).value();
  for (double t : targets) {
    Measured m;
    std::unique_ptr<KeyframeIndex> index;
    Status s = Measure(place, *views, *sel, *p.test, t, &m, &index);
    if (t == KeyframeSelectionOptions{}.coverage_target || !p.index) {
      p.index = std::move(index);
    }
    if (!s.ok()) return p.error = s.ToString(), p;
    const int64_t st_px = m.pixels[0] + m.pixels[1];
    const int64_t st_seen = m.seen[0] + m.seen[1];
    int64_t all_px = 0, all_seen = 0;
    for (int k = 0; k < 4; ++k) all_px += m.pixels[k], all_seen += m.seen[k];
    auto share = [](int64_t a, int64_t b) {
      return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
    };
    std::fprintf(
        stderr,
        "%s target %.3f: %zu keyframes of %lld, surface coverage %.4f; "
        "seen: all %.4f, static %.4f (unmovable %.4f, movable stayed %.4f), "
        "moved/new %.4f (%.4f of pixels), unlabelled %lld px; static unseen "
        "(share of static): outside %.4f, invalid %.4f, occluded %.4f, "
        "farther %.4f; index missed %.4f; at 2x tolerance static %.4f; "
        "within 1 px static %.4f; overlaps/query %.1f\n",
        place.c_str(), t, m.keyframes,
        static_cast<long long>(sel->candidate_frames), m.surface_coverage,
        share(all_seen, all_px), share(st_seen, st_px),
        share(m.seen[0], m.pixels[0]), share(m.seen[1], m.pixels[1]),
        share(m.seen[2], m.pixels[2]), share(m.pixels[2], all_px),
        static_cast<long long>(m.pixels[3]), share(m.outside, st_px),
        share(m.invalid, st_px), share(m.nearer, st_px),
        share(m.farther, st_px), share(m.index_miss, st_px),
        share(st_seen + m.seen_tol2, st_px), share(st_seen + m.seen_3x3, st_px),
        share(m.overlaps, m.queries));
    p.measured.push_back(m);
  }
  return p;
}

void BM_KeyframeCoverage(benchmark::State& state, const std::string& place) {
  Prepared& p = Prepare(place);
  if (!p.error.empty()) return state.SkipWithError(p.error.c_str());
  for (auto _ : state) {
  }
  for (const Measured& m : p.measured) {
    char name[32];
    std::snprintf(name, sizeof name, "%g", m.target);
    const int64_t st_px = m.pixels[0] + m.pixels[1];
    int64_t all_px = 0, all_seen = 0;
    for (int k = 0; k < 4; ++k) all_px += m.pixels[k], all_seen += m.seen[k];
    state.counters[std::string("kf@") + name] =
        static_cast<double>(m.keyframes);
    state.counters[std::string("seen_all@") + name] =
        all_px > 0 ? static_cast<double>(all_seen) / all_px : 0;
    state.counters[std::string("seen_static@") + name] =
        st_px > 0 ? static_cast<double>(m.seen[0] + m.seen[1]) / st_px : 0;
  }
  state.counters["candidate_frames"] =
      static_cast<double>(p.selection.candidate_frames);
  state.counters["select_s"] = p.selection.read_s * 0 + p.selection.surface_s +
                               p.selection.visible_s + p.selection.greedy_s;
}

// Selection time on every RIR_KF_SELECT_STRIDE-th training frame (default
// 1: the whole place), fast:0 one thread decoding every frame twice (no
// read-ahead, no depth cache), fast:1 the defaults; both must pick the same.
void BM_SelectKeyframes(benchmark::State& state, const std::string& place,
                        bool fast) {
  const std::string train =
      Env("RIR_SIM_DIR", "/work/pm/sim") + "/" + place + "-train";
  if (!Complete(train)) return state.SkipWithError("train phase missing");
  StatusOr<FrameViews> views =
      GroundTruthViews(train, std::stoll(Env("RIR_KF_SELECT_STRIDE", "1")));
  if (!views.ok())
    return state.SkipWithError(views.status().ToString().c_str());
  KeyframeSelectionOptions options;
  if (!fast) {
    options.read_ahead = false;
    options.depth_cache_mb = 0;
  }
  static std::map<std::string, std::vector<int64_t>> picked;
  KeyframeSelection sel;
  for (auto _ : state) {
    StatusOr<KeyframeSelection> s = SelectKeyframes(*views, options);
    if (!s.ok()) return state.SkipWithError(s.status().ToString().c_str());
    sel = *s;
  }
  auto [it, fresh] = picked.emplace(place, sel.frames);
  if (!fresh && it->second != sel.frames) {
    return state.SkipWithError("read-ahead or the cache changed the selection");
  }
  state.counters["keyframes"] = static_cast<double>(sel.frames.size());
  state.counters["read_wait_s"] = sel.read_s;
  state.counters["surface_s"] = sel.surface_s;
  state.counters["seen_sets_s"] = sel.visible_s;
  state.counters["greedy_s"] = sel.greedy_s;
  state.counters["cached_frames"] = static_cast<double>(sel.cached_frames);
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
  const auto median = [](const std::vector<double>& v) {
    std::vector<double> s = v;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    return s[s.size() / 2];
  };
  while (std::getline(places, place, ',')) {
    for (bool ahead : {false, true}) {
      benchmark::RegisterBenchmark(
          ("BM_SelectKeyframes/" + place + "/fast:" + std::to_string(ahead))
              .c_str(),
          BM_SelectKeyframes, place, ahead)
          ->Iterations(1)
          ->Repetitions(3)
          ->ComputeStatistics("median_of_3", median)
          ->ReportAggregatesOnly(false)
          ->UseRealTime()
          ->Unit(benchmark::kSecond);
    }
    benchmark::RegisterBenchmark(("BM_KeyframeCoverage/" + place).c_str(),
                                 BM_KeyframeCoverage, place)
        ->Iterations(1)
        ->Repetitions(1)
        ->Unit(benchmark::kSecond);
    benchmark::RegisterBenchmark(("BM_OverlapQuery/" + place).c_str(),
                                 BM_OverlapQuery, place)
        ->Repetitions(5)
        ->ComputeStatistics("median_of_5",
                            [](const std::vector<double>& v) {
                              std::vector<double> s = v;
                              std::nth_element(
                                  s.begin(), s.begin() + s.size() / 2, s.end());
                              return s[s.size() / 2];
                            })
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
