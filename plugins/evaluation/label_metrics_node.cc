// evaluation/LabelMetrics — the paper's per-pixel recall and precision (§7)
// of predicted label maps against ground truth (engine/vision/metrics/
// label_metrics.h has the exact definitions).
//
// Inputs:  SEQUENCE (side) rir.FrameSequence: the frames with ground-truth
//                 labels and depth, a source's SEQUENCE read one frame at a
//                 time (memory does not grow with the number of frames)
//          RIG (side) rir.Rig: camera names for the report (the
//                 sequence's cameras)
//          TRUTH (side) rir.InstanceTable: ground-truth categories and which
//                 instances are new (status "new")
//          PREDICTED (side, optional) rir.LabelMapSet: predictions and
//                 their table, or
//          PREDICTED_FILES (side, rir.Artifacts, optional) the records
//                 of label maps labels/<camera>/NNNNNN.png (NNNNNN = tick,
//                 kind labels) and their instances.yaml (kind instances),
//                 e.g. annotation/PropagateLabels' ARTIFACTS: predictions
//                 read from disk one at a time; exactly one of the two is
//                 connected
// Outputs: SUMMARY (side) std.string: one line, instance and category
//          recall/precision of the place, in percent
// Params (defaults: the options struct below and the README's table):
//          match (enum overlap|identity) how predicted ids
//          relate to ground-truth ids at instance level: "identity" when
//          they share one id space, "overlap" when predictions carry their
//          own ids (each predicted id stands for the ground-truth id it
//          overlaps most over all evaluated images)
//          report_path (path) JSON report (empty: none): place totals,
//          per-image counts and scores, and "identity": merges (a predicted
//          id of which a second object holds >= 5 % and >= 500 px; with
//          same_category when both objects share a category, the only
//          kind association can make) and fragmented objects (main object
//          of several predicted ids)
//          predicted_dir (path) instead of PREDICTED or
//          PREDICTED_FILES: a place directory written earlier (rescoring a
//          run; SEQUENCE must then select the frames it was made from)
//          unplaced (enum unlabelled|excluded) with
//          TRAJECTORY: how the images of unplaced frames count (below)
//          TRAJECTORY (side, optional) rir.Trajectory: the poses the
//                 predictions were made with (SfM's); a frame without a
//                 pose there (kMaxTrajectoryGapS, annotation_types.h) is
//                 unplaced, and the annotation nodes made no prediction
//                 for it
// Images evaluated: those in PREDICTED whose frame has ground-truth labels;
// an image in PREDICTED without a frame or without ground truth is an error
// (a silently smaller test set would inflate nothing but trust). With
// TRAJECTORY, every image with ground truth of an unplaced frame that has no
// prediction is scored as unlabelled (all its labelled pixels are missed:
// recall falls; precision changes only on pixels of new objects) or, with
// `unplaced: excluded`, left out; either way the report's "unplaced" section
// and the summary line say how many images and pixels that is, and the counter
// unplaced_images counts them.
//
// Example:
//   - name: metrics
//     type: evaluation/LabelMetrics
//     inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances,
//              PREDICTED_FILES: label_files}
//     outputs: {SUMMARY: metrics_summary}
//     params: {report_path: "${output}/label_metrics.json"}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/ports.h"
#include "engine/runtime/report.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/metrics/label_metrics.h"
#include "engine/vision/place/place_labels.h"

namespace rir::evaluation {
namespace {

nlohmann::json CountsJson(const PixelCounts& c) {
  auto number = [](double x) {
    return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x);
  };
  return {{"evaluated_px", c.evaluated},
          {"correct_px", c.correct},
          {"predicted_px", c.predicted},
          {"recall", number(c.recall())},
          {"precision", number(c.precision())}};
}

nlohmann::json ScoresJson(const LabelScores& s) {
  return {{"instance", CountsJson(s.instance)},
          {"category", CountsJson(s.category)},
          {"instance_no_new", CountsJson(s.instance_no_new)},
          {"category_no_new", CountsJson(s.category_no_new)}};
}

// pred id -> truth id -> pixels (valid depth, both labelled).
using Overlaps = std::map<int32_t, std::map<int32_t, int64_t>>;

void AddOverlaps(const cv::Mat& truth, const cv::Mat& depth,
                 const cv::Mat& predicted, Overlaps* out) {
  for (int r = 0; r < truth.rows; ++r) {
    const int32_t* t = truth.ptr<int32_t>(r);
    const float* d = depth.ptr<float>(r);
    const int32_t* p = predicted.ptr<int32_t>(r);
    for (int c = 0; c < truth.cols; ++c) {
      if (t[c] != 0 && p[c] != 0 && d[c] > 0.0f) ++(*out)[p[c]][t[c]];
    }
  }
}

// How predicted instances relate to ground-truth objects, for judging
// association: a predicted id is a merge when a second object holds at
// least 5 % (and 500 px) of its pixels; an object is fragmented when it is
// the main object of several predicted ids. A merge is `same_category` when
// both objects have one ground-truth category: only those can come from
// association, which links polygons of equal category only; the others
// are labels bleeding across an object boundary (annotation polygons,
// propagation), counted apart in `merges_same_category`.
nlohmann::json IdentityJson(const Overlaps& overlaps,
                            const InstanceTable& truth) {
  auto category = [&truth](int32_t id) -> std::string {
    auto it = truth.instances.find(id);
    return it == truth.instances.end() ? "" : it->second.category;
  };
  int64_t same_category = 0;
  std::map<int32_t, std::vector<int32_t>> fragments;  // truth -> pred ids
  nlohmann::json merges = nlohmann::json::array();
  for (const auto& [pred, truths] : overlaps) {
    std::vector<std::pair<int64_t, int32_t>> sorted;
    int64_t total = 0;
    for (const auto& [t, n] : truths) sorted.emplace_back(n, t), total += n;
    std::sort(sorted.rbegin(), sorted.rend());
    fragments[sorted[0].second].push_back(pred);
    if (sorted.size() > 1 && sorted[1].first >= 500 &&
        sorted[1].first * 20 >= total) {
      const bool same =
          !category(sorted[0].second).empty() &&
          category(sorted[0].second) == category(sorted[1].second);
      same_category += same;
      merges.push_back({{"predicted", pred},
                        {"truth", sorted[0].second},
                        {"second_truth", sorted[1].second},
                        {"same_category", same},
                        {"second_share", static_cast<double>(sorted[1].first) /
                                             static_cast<double>(total)}});
    }
  }
  nlohmann::json fragmented = nlohmann::json::object();
  for (const auto& [t, preds] : fragments) {
    if (preds.size() > 1) fragmented[std::to_string(t)] = preds;
  }
  return {{"predicted_ids", overlaps.size()},
          {"truth_ids_matched", fragments.size()},
          {"merges", merges},
          {"merges_same_category", same_category},
          {"fragmented_truth_ids", fragmented}};
}

std::string Percent(double x) {
  if (std::isnan(x)) return "n/a";
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", 100.0 * x);
  return text;
}

// One evaluated image and where its maps come from.
struct Item {
  ImageKey key;
  std::string predicted_path;  // predictions on disk, else ""
  bool unplaced = false;       // no prediction: its frame has no pose
};

// The maps of one item, kept alive by `frame` and `predicted_store` (or
// PREDICTED). Movable: no pointer into itself.
struct ItemMaps {
  std::shared_ptr<const RigFrame> frame;
  const cv::Mat* truth = nullptr;
  const cv::Mat* depth = nullptr;
  const cv::Mat* predicted_in_memory = nullptr;
  cv::Mat predicted_store;  // read from disk
  const cv::Mat& predicted() const {
    return predicted_in_memory ? *predicted_in_memory : predicted_store;
  }
};

// Ground truth from SEQUENCE, read frame by frame (the previous frame is
// cached: items come in tick order).
class TruthSource {
 public:
  // `packet`: the value of input SEQUENCE.
  Status Init(const Packet& packet, const Rig& rig) {
    StatusOr<std::shared_ptr<const FrameSequence>> sequence =
        packet.Share<FrameSequence>();
    if (!sequence.ok()) return sequence.status().WithContext("input SEQUENCE");
    sequence_ = std::move(sequence).value();
    const std::vector<Camera>& theirs = sequence_->rig().cameras;
    bool same = theirs.size() == rig.cameras.size();
    for (size_t c = 0; same && c < theirs.size(); ++c) {
      same = theirs[c].name == rig.cameras[c].name;
    }
    if (!same) {
      return InvalidArgumentError(
          "RIG's cameras are not those of the frames of SEQUENCE (" +
          sequence_->Describe() + "): the same names in the same order");
    }
    return Status::Ok();
  }
  // (tick, timestamp) of every frame, in tick order.
  std::vector<std::pair<int64_t, double>> Ticks() const {
    std::vector<std::pair<int64_t, double>> out;
    for (int64_t i = 0; i < sequence_->size(); ++i) {
      out.emplace_back(sequence_->tick(i), sequence_->timestamp_s(i));
    }
    return out;
  }
  bool Has(int64_t tick) const { return sequence_->IndexOfTick(tick) >= 0; }
  StatusOr<std::shared_ptr<const RigFrame>> Frame(int64_t tick) {
    if (tick != last_tick_) {
      StatusOr<std::shared_ptr<const RigFrame>> frame =
          sequence_->Read(sequence_->IndexOfTick(tick));
      if (!frame.ok()) return frame.status().WithContext("SEQUENCE");
      last_ = std::move(frame).value();
      last_tick_ = tick;
    }
    return last_;
  }

 private:
  std::shared_ptr<const FrameSequence> sequence_;
  std::shared_ptr<const RigFrame> last_;
  int64_t last_tick_ = -1;
};

// The frames without a pose in the trajectory and their images with ground
// truth (counted while scoring).
struct Unplaced {
  std::vector<int64_t> ticks;
  int64_t images = 0;
  int64_t truth_px = 0;  // labelled pixels with depth: what recall misses
};

// Adds an unplaced item for every image of a frame without a pose in
// `trajectory` that has no prediction (one made anyway is scored as it is).
void AddUnplaced(const Trajectory& trajectory, const TruthSource& source,
                 size_t num_cameras, std::vector<Item>* items,
                 Unplaced* unplaced) {
  std::set<ImageKey> predicted;
  for (const Item& item : *items) predicted.insert(item.key);
  for (const auto& [tick, stamp_s] : source.Ticks()) {
    if (PlacedPose(trajectory, stamp_s)) continue;
    unplaced->ticks.push_back(tick);
    for (size_t c = 0; c < num_cameras; ++c) {
      const ImageKey key{tick, static_cast<int>(c)};
      if (!predicted.count(key)) items->push_back({key, "", true});
    }
  }
  std::sort(items->begin(), items->end(),
            [](const Item& a, const Item& b) { return a.key < b.key; });
}

// The node's params (the defaults are the fields' initial values).
struct LabelMetricsOptions {
  std::string unplaced = "unlabelled";
  std::string match = "overlap";
  std::string report_path;
  std::string predicted_dir;
};

const ParamBinding<LabelMetricsOptions>& LabelMetricsParams() {
  static const ParamBinding<LabelMetricsOptions> b = [] {
    using O = LabelMetricsOptions;
    ParamBinding<O> p;
    p.Bind("unplaced", &O::unplaced,
           "with TRAJECTORY: images of unplaced frames are scored as "
           "unlabelled, or excluded (reported either way)")
        .Choices({"unlabelled", "excluded"});
    p.Bind("match", &O::match, "how predicted ids relate to ground-truth ids")
        .Choices({"overlap", "identity"});
    p.Bind("report_path", &O::report_path, "JSON report file").OutputFile();
    p.Bind("predicted_dir", &O::predicted_dir,
           "a place directory written earlier (labels/, instances.yaml), "
           "instead of PREDICTED(_FILES)")
        .Path();
    return p;
  }();
  return b;
}

class LabelMetrics : public Node {
 public:
  static constexpr SideIn<FrameSequence> kSequence{
      "SEQUENCE", "frames with ground-truth labels"};
  static constexpr SideIn<Rig> kRig{"RIG", "the rig (camera names)"};
  static constexpr SideIn<InstanceTable> kTruth{
      "TRUTH",
      "ground-truth instance table (a sequence without one is not scored)",
      kOptionalPort};
  static constexpr SideIn<LabelMapSet> kPredicted{
      "PREDICTED", "predicted label maps", kOptionalPort};
  static constexpr SideIn<ArtifactList> kPredictedFiles{
      "PREDICTED_FILES",
      "records of predicted labels/ and instances.yaml, read one map at a "
      "time",
      kOptionalPort};
  static constexpr SideIn<Trajectory> kTrajectory{
      "TRAJECTORY",
      "the poses the predictions were made with: frames without one are "
      "unplaced",
      kOptionalPort};
  static constexpr SideOut<std::string> kSummary{"SUMMARY",
                                                 "one-line summary, percent"};

  static NodeContract Contract() {
    NodeContract c("evaluation/LabelMetrics",
                   "Per-pixel recall and precision of labels (paper §7).");
    c.Input(kSequence);
    c.Input(kRig.Spec().SameSourceAs(kSequence.name()));
    c.Input(kTruth).Input(kPredicted);
    c.Input(kPredictedFiles.Spec().Artifacts({"labels", "instances"}));
    c.Input(kTrajectory.Spec().SameSourceAs(kSequence.name()));
    c.Output(kSummary);
    LabelMetricsParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const LabelMetricsOptions options =
        LabelMetricsParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    RIR_ASSIGN_OR_RETURN(const InstanceTable* truth, ctx.Input(kTruth));
    if (truth == nullptr) return NotScored(ctx, options);
    const std::string& dir_param = options.predicted_dir;
    const int sources = ctx.IsConnected(kPredictedFiles) +
                        ctx.IsConnected(kPredicted) + !dir_param.empty();
    if (sources != 1) {
      return InvalidArgumentError(
          "give the predictions one way: PREDICTED, PREDICTED_FILES or "
          "param predicted_dir");
    }
    const bool from_dir = !ctx.IsConnected(kPredicted);
    const LabelMapSet empty;
    const LabelMapSet* predicted = &empty;
    if (!from_dir) {
      RIR_ASSIGN_OR_RETURN(predicted, Required(ctx, kPredicted));
    }
    std::vector<std::string> cameras;
    for (const Camera& cam : rig->cameras) cameras.push_back(cam.name);
    TruthSource source;
    RIR_RETURN_IF_ERROR(source.Init(ctx.InputPacket(kSequence), *rig));
    std::vector<Item> items;
    InstanceTable predicted_instances = predicted->instances;
    if (from_dir) {
      std::string labels_dir = dir_param + "/labels";
      std::string instances_path = dir_param + "/instances.yaml";
      if (dir_param.empty()) {
        RIR_ASSIGN_OR_RETURN(const ArtifactList* files,
                             Required(ctx, kPredictedFiles));
        RIR_ASSIGN_OR_RETURN(
            const Artifact* labels,
            RequireArtifact(*files, "labels", "PREDICTED_FILES"));
        RIR_ASSIGN_OR_RETURN(
            const Artifact* instances,
            RequireArtifact(*files, "instances", "PREDICTED_FILES"));
        labels_dir = labels->path;
        instances_path = instances->path;
      }
      RIR_ASSIGN_OR_RETURN(predicted_instances,
                           ReadInstanceTable(instances_path));
      // Only the layout's NNNNNN.png: another numbered file ("12.png") in
      // the folder is not a prediction of this run. In key order.
      for (const auto& [key, path] : ListLabelMaps(labels_dir, cameras)) {
        items.push_back({key, path});
      }
    } else {
      for (const auto& [key, ids] : predicted->ids) items.push_back({key, ""});
    }
    Unplaced unplaced;
    if (ctx.IsConnected(kTrajectory)) {
      RIR_ASSIGN_OR_RETURN(const Trajectory* trajectory,
                           Required(ctx, kTrajectory));
      AddUnplaced(*trajectory, source, cameras.size(), &items, &unplaced);
    }
    if (items.empty()) {
      return FailedPreconditionError(
          "no predicted label maps (PREDICTED holds none, or the labels "
          "folder has no <camera>/NNNNNN.png)");
    }
    auto load = [&](const Item& item) -> StatusOr<ItemMaps> {
      const std::string name = ImageKeyName(item.key, cameras);
      if (!source.Has(item.key.tick) || item.key.camera < 0 ||
          item.key.camera >= static_cast<int>(cameras.size())) {
        return InvalidArgumentError("PREDICTED: image " + name +
                                    " is not among the frames");
      }
      ItemMaps m;
      RIR_ASSIGN_OR_RETURN(m.frame, source.Frame(item.key.tick));
      const RigFrame& f = *m.frame;
      if (static_cast<int>(f.labels.size()) <= item.key.camera ||
          !f.labels[item.key.camera] ||
          static_cast<int>(f.images.size()) <= item.key.camera) {
        if (item.unplaced) return m;  // nothing to score: m.truth stays null
        return FailedPreconditionError("PREDICTED: image " + name +
                                       " has no ground-truth labels");
      }
      m.truth = &f.labels[item.key.camera]->ids;
      m.depth = &f.images[item.key.camera].depth;
      if (item.unplaced) {
        m.predicted_store = cv::Mat(m.truth->size(), CV_32SC1, cv::Scalar(0));
      } else if (item.predicted_path.empty()) {
        m.predicted_in_memory = &predicted->ids.at(item.key);
      } else {
        RIR_ASSIGN_OR_RETURN(m.predicted_store,
                             ReadLabelImage(item.predicted_path));
      }
      return m;
    };
    LabelMatch match;
    if (options.match == "overlap") {
      OverlapMatcher matcher;
      for (const Item& item : items) {
        if (item.unplaced) continue;  // predicts nothing: no overlap
        RIR_ASSIGN_OR_RETURN(ItemMaps m, load(item));
        RIR_RETURN_IF_ERROR(matcher.Add(*m.truth, *m.depth, m.predicted(),
                                        ImageKeyName(item.key, cameras)));
      }
      match = matcher.Match();
    }
    LabelEvaluator evaluator(*truth, predicted_instances, match);
    LabelScores place;
    Overlaps overlaps;
    nlohmann::json per_image = nlohmann::json::array();
    const bool score_unplaced = options.unplaced == "unlabelled";
    int64_t scored = 0;
    for (const Item& item : items) {
      const std::string name = ImageKeyName(item.key, cameras);
      RIR_ASSIGN_OR_RETURN(ItemMaps m, load(item));
      if (m.truth == nullptr) continue;  // unplaced, without ground truth
      RIR_ASSIGN_OR_RETURN(
          LabelScores s,
          evaluator.Evaluate(*m.truth, *m.depth, m.predicted(), name));
      if (item.unplaced) {
        ++unplaced.images;
        unplaced.truth_px += s.instance.evaluated;
        if (!score_unplaced) continue;
      }
      AddOverlaps(*m.truth, *m.depth, m.predicted(), &overlaps);
      place += s;
      ++scored;
      nlohmann::json j = ScoresJson(s);
      j["image"] = name;
      if (item.unplaced) j["unplaced"] = true;
      per_image.push_back(j);
    }
    std::string unplaced_text;
    if (unplaced.images > 0) {
      unplaced_text = "; " + std::to_string(unplaced.images) + " images of " +
                      std::to_string(unplaced.ticks.size()) +
                      " unplaced frames (" + std::to_string(unplaced.truth_px) +
                      " px) " +
                      (score_unplaced ? "scored as unlabelled" : "excluded");
    }
    const std::string summary =
        "instance recall " + Percent(place.instance.recall()) + " precision " +
        Percent(place.instance.precision()) + ", category recall " +
        Percent(place.category.recall()) + " precision " +
        Percent(place.category.precision()) + " (" + std::to_string(scored) +
        " images, " + std::to_string(place.instance.evaluated) + " px" +
        unplaced_text + ")";
    if (unplaced.images > 0) {
      ctx.SetStatus(unplaced_text.substr(2));
      std::cerr << ctx.node_name() << ": " << unplaced_text.substr(2) << "\n";
    }
    ctx.AddCounter("images", static_cast<double>(scored));
    ctx.AddCounter("unplaced_images", static_cast<double>(unplaced.images));
    // NaN (nothing evaluated) would make the run report invalid JSON.
    auto counter = [&ctx](const char* name, double x) {
      if (!std::isnan(x)) ctx.AddCounter(name, x);
    };
    counter("instance_recall", place.instance.recall());
    counter("instance_precision", place.instance.precision());
    counter("category_recall", place.category.recall());
    counter("category_precision", place.category.precision());
    const std::string& path = options.report_path;
    if (!path.empty()) {
      nlohmann::json report = {{"metric", "paper section 7, per pixel"},
                               {"match", options.match},
                               {"summary", summary},
                               {"place", ScoresJson(place)},
                               {"identity", IdentityJson(overlaps, *truth)},
                               {"images", per_image}};
      if (ctx.IsConnected(kTrajectory)) {
        report["unplaced"] = {
            {"frames", unplaced.ticks.size()},
            {"ticks", unplaced.ticks},
            {"images", unplaced.images},
            {"truth_px", unplaced.truth_px},
            {"treatment",
             score_unplaced ? "scored as unlabelled" : "excluded"}};
      }
      RIR_RETURN_IF_ERROR(WriteFileAtomically(path, report.dump(2) + "\n"));
    }
    return ctx.Emit(kSummary, summary);
  }

 private:
  // No instance table: a sequence without ground-truth labels (a real
  // recording) is not scored, and the summary and report say so. One that
  // has labels but no table is an error.
  Status NotScored(NodeContext& ctx, const LabelMetricsOptions& options) {
    RIR_ASSIGN_OR_RETURN(const FrameSequence* sequence, ctx.Input(kSequence));
    if (sequence->size() > 0) {
      RIR_ASSIGN_OR_RETURN(std::shared_ptr<const RigFrame> first,
                           sequence->Read(0));
      for (const std::optional<LabelMap>& labels : first->labels) {
        if (labels && !labels->ids.empty()) {
          return InvalidArgumentError(
              "input TRUTH: " + sequence->Describe() +
              " has ground-truth labels but no instance table to score them "
              "with (instances.yaml)");
        }
      }
    }
    const std::string summary =
        "not scored: " + sequence->Describe() + " has no ground-truth labels";
    ctx.SetStatus(summary);
    if (!options.report_path.empty()) {
      const nlohmann::json report = {{"metric", "paper section 7, per pixel"},
                                     {"scored", false},
                                     {"summary", summary}};
      RIR_RETURN_IF_ERROR(
          WriteFileAtomically(options.report_path, report.dump(2) + "\n"));
    }
    return ctx.Emit(kSummary, summary);
  }

  // An optional input that is connected: its value, or the error of a
  // required port when its producer gave none.
  template <typename T>
  static StatusOr<const T*> Required(NodeContext& ctx, const SideIn<T>& port) {
    return ctx.Input<T>(port.name());
  }
};

}  // namespace

Status RegisterLabelMetrics(NodeRegistry& registry) {
  return registry.Register<LabelMetrics>();
}

}  // namespace rir::evaluation
