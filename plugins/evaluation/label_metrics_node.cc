// evaluation/LabelMetrics — the paper's per-pixel recall and precision (§7)
// of predicted label maps against ground truth (engine/vision/
// label_metrics.h has the exact definitions).
//
// Inputs:  FRAMES (stream, collected) rir.RigFrame with ground-truth labels
//                 and depth
//          RIG (side) rir.Rig: camera names for the report
//          TRUTH (side) rir.InstanceTable: ground-truth categories and which
//                 instances are new (status "new")
//          PREDICTED (side) rir.LabelMapSet: predictions and their table
// Outputs: SUMMARY (side) std.string: one line, instance and category
//          recall/precision of the place, in percent
// Params:  match (enum overlap|identity, default overlap) how predicted ids
//          relate to ground-truth ids at instance level: "identity" when
//          they share one id space, "overlap" when predictions carry their
//          own ids (each predicted id stands for the ground-truth id it
//          overlaps most over all evaluated images)
//          report_path (path, default "") JSON report: place totals and
//          per-image counts and scores
// Images evaluated: those in PREDICTED whose frame has ground-truth labels;
// an image in PREDICTED without a frame or without ground truth is an error
// (a silently smaller test set would inflate nothing but trust).
//
// Example:
//   - name: metrics
//     type: evaluation/LabelMetrics
//     inputs: {FRAMES: frames, RIG: rig, TRUTH: gt_instances,
//              PREDICTED: propagated}
//     outputs: {SUMMARY: metrics_summary}
//     params: {report_path: "${output}/label_metrics.json"}

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/report.h"
#include "engine/vision/annotation_types.h"
#include "engine/vision/label_metrics.h"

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

std::string Percent(double x) {
  if (std::isnan(x)) return "n/a";
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", 100.0 * x);
  return text;
}

struct Item {
  ImageKey key;
  const cv::Mat* truth = nullptr;
  const cv::Mat* depth = nullptr;
  const cv::Mat* predicted = nullptr;
};

class LabelMetrics : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("evaluation/LabelMetrics",
                   "Per-pixel recall and precision of labels (paper §7).");
    c.Input(StreamPort<RigFrame>("FRAMES", "frames with ground-truth labels")
                .Collect());
    c.Input(SidePort<Rig>("RIG", "the rig (camera names)"));
    c.Input(SidePort<InstanceTable>("TRUTH", "ground-truth instance table"));
    c.Input(SidePort<LabelMapSet>("PREDICTED", "predicted label maps"));
    c.Output(SidePort<std::string>("SUMMARY", "one-line summary, percent"));
    c.params.Enum("match", "overlap", {"overlap", "identity"},
                  "how predicted ids relate to ground-truth ids");
    c.params.Path("report_path", "", "JSON report file");
    return c;
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input<Rig>("RIG"));
    RIR_ASSIGN_OR_RETURN(const InstanceTable* truth,
                         ctx.Input<InstanceTable>("TRUTH"));
    RIR_ASSIGN_OR_RETURN(const LabelMapSet* predicted,
                         ctx.Input<LabelMapSet>("PREDICTED"));
    std::vector<std::string> cameras;
    for (const Camera& cam : rig->cameras) cameras.push_back(cam.name);
    std::map<int64_t, const RigFrame*> frames;
    for (const Packet& packet : ctx.Collected("FRAMES")) {
      RIR_ASSIGN_OR_RETURN(const RigFrame* frame, packet.Get<RigFrame>());
      frames[frame->tick] = frame;
    }
    std::vector<Item> items;
    for (const auto& [key, ids] : predicted->ids) {
      const std::string name = ImageKeyName(key, cameras);
      auto it = frames.find(key.tick);
      if (it == frames.end() || key.camera < 0 ||
          key.camera >= static_cast<int>(it->second->images.size())) {
        return InvalidArgumentError("PREDICTED: image " + name +
                                    " is not among the frames");
      }
      const RigFrame& f = *it->second;
      if (static_cast<int>(f.labels.size()) <= key.camera ||
          !f.labels[key.camera]) {
        return FailedPreconditionError("PREDICTED: image " + name +
                                       " has no ground-truth labels");
      }
      items.push_back(
          {key, &f.labels[key.camera]->ids, &f.images[key.camera].depth, &ids});
    }
    LabelMatch match;
    if (ctx.params().GetString("match") == "overlap") {
      OverlapMatcher matcher;
      for (const Item& item : items) {
        RIR_RETURN_IF_ERROR(matcher.Add(*item.truth, *item.depth,
                                        *item.predicted,
                                        ImageKeyName(item.key, cameras)));
      }
      match = matcher.Match();
    }
    LabelEvaluator evaluator(*truth, predicted->instances, match);
    LabelScores place;
    nlohmann::json per_image = nlohmann::json::array();
    for (const Item& item : items) {
      const std::string name = ImageKeyName(item.key, cameras);
      RIR_ASSIGN_OR_RETURN(
          LabelScores s,
          evaluator.Evaluate(*item.truth, *item.depth, *item.predicted, name));
      place += s;
      nlohmann::json j = ScoresJson(s);
      j["image"] = name;
      per_image.push_back(j);
    }
    const std::string summary =
        "instance recall " + Percent(place.instance.recall()) + " precision " +
        Percent(place.instance.precision()) + ", category recall " +
        Percent(place.category.recall()) + " precision " +
        Percent(place.category.precision()) + " (" +
        std::to_string(items.size()) + " images, " +
        std::to_string(place.instance.evaluated) + " px)";
    ctx.AddCounter("images", static_cast<double>(items.size()));
    // NaN (nothing evaluated) would make the run report invalid JSON.
    auto counter = [&ctx](const char* name, double x) {
      if (!std::isnan(x)) ctx.AddCounter(name, x);
    };
    counter("instance_recall", place.instance.recall());
    counter("instance_precision", place.instance.precision());
    counter("category_recall", place.category.recall());
    counter("category_precision", place.category.precision());
    const std::string& path = ctx.params().GetString("report_path");
    if (!path.empty()) {
      nlohmann::json report = {{"metric", "paper section 7, per pixel"},
                               {"match", ctx.params().GetString("match")},
                               {"summary", summary},
                               {"place", ScoresJson(place)},
                               {"images", per_image}};
      RIR_RETURN_IF_ERROR(WriteFileAtomically(path, report.dump(2) + "\n"));
    }
    return ctx.Emit("SUMMARY", summary);
  }
};

}  // namespace

Status RegisterLabelMetrics(NodeRegistry& registry) {
  return registry.Register<LabelMetrics>();
}

}  // namespace rir::evaluation
