#include "engine/vision/place/keyframes.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <queue>
#include <sstream>
#include <utility>

#include "engine/runtime/report.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "engine/vision/place/place_labels.h"

namespace rir {
namespace {

constexpr char kFormat[] = "rir.keyframes";
constexpr int kVersion = 1;

std::string TickName(int64_t tick) { return "tick " + std::to_string(tick); }

// Views of one rig frame: [begin, end) into FrameViews::views.
struct FrameRange {
  size_t begin = 0, end = 0;
};

std::vector<FrameRange> GroupByFrame(const FrameViews& views) {
  std::vector<FrameRange> out;
  for (size_t i = 0; i < views.views.size(); ++i) {
    if (out.empty() ||
        views.views[out.back().begin].index != views.views[i].index) {
      out.push_back({i, i});
    }
    out.back().end = i + 1;
  }
  return out;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

// Reads the rig frames frames[order[0]], frames[order[1]], ..., decoding the
// next one on a second thread while the caller works on the current one
// (FrameSequence::Read is thread-safe): PNG decoding is about as costly as
// a pass's geometry, so the two overlap on two cores. Adds the time spent
// waiting for a frame to *wait_s.
class FramePrefetcher {
 public:
  using Frame = StatusOr<std::shared_ptr<const RigFrame>>;
  FramePrefetcher(const FrameViews& views,
                  const std::vector<FrameRange>& frames,
                  std::vector<size_t> order, bool read_ahead, double* wait_s)
      : views_(views),
        frames_(frames),
        order_(std::move(order)),
        read_ahead_(read_ahead),
        wait_s_(wait_s) {
    Start(0);
  }
  ~FramePrefetcher() {
    if (next_.valid()) next_.wait();
  }

  // The next frame of `order`, checked against the rig.
  Frame Next() {
    const auto start = std::chrono::steady_clock::now();
    Frame frame = next_.get();
    *wait_s_ += Seconds(start);
    Start(++pos_);
    if (!frame.ok()) return frame.status().WithContext("SEQUENCE");
    if ((*frame)->images.size() != views_.rig.cameras.size()) {
      return InvalidArgumentError(
          "SEQUENCE: " + TickName((*frame)->tick) + " has " +
          std::to_string((*frame)->images.size()) + " images, the rig " +
          std::to_string(views_.rig.cameras.size()) + " cameras");
    }
    return frame;
  }

 private:
  void Start(size_t pos) {
    if (pos >= order_.size()) return;
    const FrameSequence* seq = views_.sequence.get();
    const int64_t index = views_.views[frames_[order_[pos]].begin].index;
    next_ = std::async(read_ahead_ ? std::launch::async : std::launch::deferred,
                       [seq, index]() -> Frame { return seq->Read(index); });
  }

  const FrameViews& views_;
  const std::vector<FrameRange>& frames_;
  const std::vector<size_t> order_;
  size_t pos_ = 0;
  bool read_ahead_;
  double* wait_s_;
  std::future<Frame> next_;
};

}  // namespace

double KeyframeSelection::coverage() const {
  if (coverable_voxels <= 0 || covered_after.empty()) return 0.0;
  return static_cast<double>(covered_after.back()) /
         static_cast<double>(coverable_voxels);
}

StatusOr<KeyframeSelection> SelectKeyframes(
    const FrameViews& views, const KeyframeSelectionOptions& options) {
  if (views.views.empty()) return InvalidArgumentError("no placed frames");
  if (!(options.coverage_target > 0.0 && options.coverage_target <= 1.0)) {
    return InvalidArgumentError("coverage_target must be in (0, 1]");
  }
  if (options.pixel_stride < 1 || options.min_points < 1 ||
      options.min_points > 255) {
    return InvalidArgumentError(
        "pixel_stride must be >= 1 and min_points in 1..255");
  }
  if (views.sequence == nullptr) return InvalidArgumentError("no SEQUENCE");
  KeyframeSelection out;
  RIR_ASSIGN_OR_RETURN(SurfaceGrid grid,
                       SurfaceGrid::Create(options.voxel_size_m));
  const std::vector<FrameRange> frames = GroupByFrame(views);
  auto start = std::chrono::steady_clock::now();
  // Depth images pass 2 takes from memory: per frame, per view (shared
  // with the decoded frame, whose colour is freed).
  std::vector<std::vector<cv::Mat>> cached(frames.size());
  std::vector<size_t> reread;  // frames pass 2 decodes again
  {
    std::vector<size_t> all(frames.size());
    for (size_t k = 0; k < all.size(); ++k) all[k] = k;
    FramePrefetcher reader(views, frames, std::move(all), options.read_ahead,
                           &out.read_s);
    const double budget = options.depth_cache_mb * 1024.0 * 1024.0;
    double used = 0;
    for (size_t k = 0; k < frames.size(); ++k) {  // pass 1: the surface
      RIR_ASSIGN_OR_RETURN(std::shared_ptr<const RigFrame> frame,
                           reader.Next());
      double bytes = 0;
      for (size_t i = frames[k].begin; i < frames[k].end; ++i) {
        const View& view = views.views[i];
        const cv::Mat& depth =
            frame->images[static_cast<size_t>(view.key.camera)].depth;
        Status added = grid.AddDepth(*view.camera, view.world_from_camera,
                                     depth, options.pixel_stride);
        if (!added.ok()) return added.WithContext(TickName(view.key.tick));
        bytes += static_cast<double>(depth.total() * depth.elemSize());
      }
      if (used + bytes <= budget) {
        used += bytes;
        for (size_t i = frames[k].begin; i < frames[k].end; ++i) {
          cached[k].push_back(
              frame->images[static_cast<size_t>(views.views[i].key.camera)]
                  .depth);
        }
      } else {
        reread.push_back(k);
      }
    }
    out.cached_frames = static_cast<int64_t>(frames.size() - reread.size());
  }
  grid.Finalize(options.min_points);
  out.surface_s = Seconds(start);

  start = std::chrono::steady_clock::now();
  const size_t num_bits = grid.num_words() * 64;
  Votes votes;
  votes.seen.assign(num_bits, 0);
  votes.through.assign(num_bits, 0);
  std::vector<VisibleSet> sees;  // per rig frame: union of its cameras
  sees.reserve(frames.size());
  {
    FramePrefetcher reader(views, frames, reread, options.read_ahead,
                           &out.read_s);
    for (size_t k = 0; k < frames.size(); ++k) {  // pass 2: who sees what
      std::shared_ptr<const RigFrame> frame;
      if (cached[k].empty()) {
        RIR_ASSIGN_OR_RETURN(frame, reader.Next());
      }
      VisibleSet frame_set;
      for (size_t i = frames[k].begin; i < frames[k].end; ++i) {
        const View& view = views.views[i];
        const cv::Mat& depth =
            frame != nullptr
                ? frame->images[static_cast<size_t>(view.key.camera)].depth
                : cached[k][i - frames[k].begin];
        StatusOr<VisibleSet> set =
            grid.Visible(*view.camera, view.world_from_camera, depth,
                         options.visibility, &votes);
        if (!set.ok()) {
          return set.status().WithContext(TickName(view.key.tick));
        }
        frame_set = grid.Union(frame_set, *set);
      }
      sees.push_back(std::move(frame_set));
      cached[k].clear();
    }
  }
  out.visible_s = Seconds(start);
  start = std::chrono::steady_clock::now();
  // Dropped voxels start out covered: they never add to a gain.
  std::vector<uint64_t> covered(grid.num_words(), 0);
  if (options.drop_seen_through) {
    for (size_t b = 0; b < num_bits; ++b) {
      if (votes.through[b] > votes.seen[b]) {
        covered[b / 64] |= uint64_t{1} << (b % 64);
      }
    }
  }
  votes = {};
  const std::vector<uint64_t> dropped = covered;
  std::vector<uint64_t> coverable = covered;
  for (const VisibleSet& set : sees) grid.Mark(set, &coverable);
  out.surface_voxels = grid.num_surface_voxels();
  out.candidate_frames = static_cast<int64_t>(frames.size());
  for (size_t w = 0; w < coverable.size(); ++w) {
    out.coverable_voxels += __builtin_popcountll(coverable[w] & ~dropped[w]);
  }
  const int64_t enough = static_cast<int64_t>(std::ceil(
      options.coverage_target * static_cast<double>(out.coverable_voxels)));

  // Lazy greedy: (gain, -frame) max-heap with possibly stale gains.
  std::priority_queue<std::pair<int64_t, int64_t>> heap;
  for (size_t i = 0; i < sees.size(); ++i) {
    heap.emplace(grid.CountNew(sees[i], covered), -static_cast<int64_t>(i));
  }
  int64_t done = 0;
  while (!heap.empty() && done < enough) {
    if (options.max_keyframes > 0 &&
        static_cast<int64_t>(out.frames.size()) >= options.max_keyframes) {
      break;
    }
    auto [stale, neg_i] = heap.top();
    heap.pop();
    const size_t i = static_cast<size_t>(-neg_i);
    const int64_t gain = grid.CountNew(sees[i], covered);
    if (gain < stale && !heap.empty() &&
        std::make_pair(gain, neg_i) < heap.top()) {
      heap.emplace(gain, neg_i);  // another frame may be better now
      continue;
    }
    if (gain < 1) break;
    grid.Mark(sees[i], &covered);
    done += gain;
    const View& first = views.views[frames[i].begin];
    out.frames.push_back(first.index);
    out.ticks.push_back(first.key.tick);
    out.covered_after.push_back(done);
  }
  out.greedy_s = Seconds(start);
  return out;
}

StatusOr<KeyframeWriteStats> WriteKeyframes(
    const std::string& dir, const FrameViews& views,
    const KeyframeSelection& selection, const PlaceLabels* labels,
    const KeyframeSelectionOptions& options, const std::string& made_by,
    bool overwrite) {
  if (selection.frames.empty()) {
    return InvalidArgumentError(dir + ": no keyframes to write");
  }
  RigSequenceWriterOptions wopts;
  wopts.overwrite = overwrite;
  RIR_ASSIGN_OR_RETURN(
      std::unique_ptr<RigSequenceWriter> writer,
      RigSequenceWriter::Create(dir, views.rig, std::nullopt, wopts));
  if (labels != nullptr) {
    RIR_RETURN_IF_ERROR(writer->WriteInstances(labels->instances()));
  } else if (views.sequence != nullptr) {
    // Ground-truth labels: the sequence's own table, when it has one.
    std::error_code ec;
    const std::string table = views.sequence->path() + "/instances.yaml";
    if (!views.sequence->path().empty() && std::filesystem::exists(table, ec)) {
      std::ifstream in(table);
      std::stringstream text;
      text << in.rdbuf();
      RIR_RETURN_IF_ERROR(WriteFileAtomically(
          writer->write_path() + "/instances.yaml", text.str()));
    }
  }
  std::vector<FrameRange> ranges = GroupByFrame(views);
  std::map<int64_t, size_t> range_of;  // frame index -> range
  for (size_t r = 0; r < ranges.size(); ++r) {
    range_of[views.views[ranges[r].begin].index] = r;
  }
  std::vector<std::pair<int64_t, size_t>> order;  // (frame index, pick)
  for (size_t k = 0; k < selection.frames.size(); ++k) {
    order.emplace_back(selection.frames[k], k);
  }
  std::sort(order.begin(), order.end());
  KeyframeWriteStats stats;
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "format" << YAML::Value << kFormat
    << YAML::Key << "version" << YAML::Value << kVersion;
  y << YAML::Key << "made_by" << YAML::Value << made_by;
  y << YAML::Key << "poses" << YAML::Value
    << "groundtruth.txt: world_from_base of each keyframe from the training "
       "trajectory (SfM); world_from_camera = world_from_base * "
       "base_from_camera of rig.yaml";
  y << YAML::Key << "selection" << YAML::Value << YAML::BeginMap << YAML::Key
    << "voxel_size_m" << YAML::Value << options.voxel_size_m << YAML::Key
    << "coverage_target" << YAML::Value << options.coverage_target << YAML::Key
    << "max_keyframes" << YAML::Value << options.max_keyframes << YAML::Key
    << "candidate_frames" << YAML::Value << selection.candidate_frames
    << YAML::Key << "surface_voxels" << YAML::Value << selection.surface_voxels
    << YAML::Key << "coverable_voxels" << YAML::Value
    << selection.coverable_voxels << YAML::Key << "coverage" << YAML::Value
    << selection.coverage() << YAML::EndMap;
  y << YAML::Key << "keyframes" << YAML::Value << YAML::BeginSeq;
  int64_t tick = 0;
  for (const auto& [index, pick] : order) {
    auto it = range_of.find(index);
    if (it == range_of.end()) {
      return InvalidArgumentError("keyframe frame " + std::to_string(index) +
                                  " is not a placed frame");
    }
    const FrameRange& f = ranges[it->second];
    const View& first = views.views[f.begin];
    RIR_ASSIGN_OR_RETURN(ViewImages loaded, views.Load(first));
    RigFrame frame;
    frame.tick = tick;
    frame.timestamp_s = loaded.frame->timestamp_s;
    frame.images = loaded.frame->images;
    frame.world_from_base =
        first.world_from_camera * first.camera->base_from_camera.Inverse();
    frame.labels.assign(frame.images.size(), std::nullopt);
    int labelled = 0;
    for (size_t i = f.begin; i < f.end; ++i) {
      const View& v = views.views[i];
      const size_t c = static_cast<size_t>(v.key.camera);
      if (labels != nullptr) {
        RIR_ASSIGN_OR_RETURN(cv::Mat map, labels->ReadIfAny(v.key));
        if (!map.empty()) frame.labels[c] = LabelMap{map};
      } else if (c < loaded.frame->labels.size()) {
        frame.labels[c] = loaded.frame->labels[c];
      }
      labelled += frame.labels[c].has_value();
    }
    stats.images += static_cast<int64_t>(frame.images.size());
    stats.labelled_images += labelled;
    RIR_RETURN_IF_ERROR(writer->Write(frame));
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "tick" << YAML::Value
      << tick << YAML::Key << "training_tick" << YAML::Value << first.key.tick
      << YAML::Key << "pick" << YAML::Value << pick << YAML::Key
      << "labelled_images" << YAML::Value << labelled << YAML::EndMap;
    ++tick;
  }
  y << YAML::EndSeq << YAML::EndMap;
  RIR_RETURN_IF_ERROR(WriteFileAtomically(
      writer->write_path() + "/keyframes.yaml", std::string(y.c_str()) + "\n"));
  RIR_RETURN_IF_ERROR(writer->Finish());
  return stats;
}

}  // namespace rir
