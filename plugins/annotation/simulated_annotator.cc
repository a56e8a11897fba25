// annotation/SimulatedAnnotator — ground-truth masks of chosen images become
// LabelMe polygons the way a careful human would draw them.
//
// Inputs:  SEQUENCE (side) rir.FrameSequence with ground-truth labels, a
//          source's frames (frame_views.h)
//          RIG (side) rir.Rig;  TRAJECTORY (side, optional) unused for
//          drawing, accepted so the node wires like the other stages
//          TRUTH (side) rir.InstanceTable: categories of the ground-truth ids
//          SELECTION (side, optional) rir.ImageSelection: images to annotate;
//          unconnected: every camera of the frames whose tick is in `ticks`
// Outputs: ANNOTATIONS (side) rir.AnnotationSet
// Params (defaults: the options struct below and the README's table):
//          ticks (number list) frames to annotate without SELECTION
//          simplify_px (px) approxPolyDP tolerance
//          boundary_noise_px (px) sd of vertex jitter
//          min_area_px (px) regions smaller are not drawn
//          name_variation (bool) casing/separators/plurals
//          categories (string list) the place's list; empty: TRUTH's
//          seed (int) for noise and name variation
// What a human does and the simulation copies: one polygon per visible
// part (outer contour, cv::findContours), parts of one object share a
// group_id, group ids are 0.. per image in drawing order (no global ids),
// larger objects are drawn first so that smaller ones in front paint over
// them, vertices every few pixels, and names written loosely ("Coffee Mugs"
// for coffee_mug) that CanonicalCategory maps back.
//
// Example:
//   - name: annotate
//     type: annotation/SimulatedAnnotator
//     inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances}
//     outputs: {ANNOTATIONS: annotations}
//     params: {ticks: [0, 5]}

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "engine/runtime/param_binding.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/io/labelme.h"
#include "plugins/annotation/annotation_nodes.h"

namespace rir::annotation {
namespace {

std::string VaryName(const std::string& category, std::mt19937& rng) {
  std::string name = category;
  std::uniform_int_distribution<int> pick(0, 4);
  switch (pick(rng)) {
    case 0:
      break;  // as in the list
    case 1:   // "coffee mug"
      std::replace(name.begin(), name.end(), '_', ' ');
      break;
    case 2: {  // "Coffee Mug"
      bool start = true;
      for (char& c : name) {
        if (c == '_') c = ' ';
        if (start) c = static_cast<char>(std::toupper(c));
        start = c == ' ';
      }
      break;
    }
    case 3:  // "coffee_mugs"
      name += "s";
      break;
    case 4:  // "COFFEE-MUG "
      for (char& c : name) {
        c = c == '_' ? '-' : static_cast<char>(std::toupper(c));
      }
      name += " ";
      break;
  }
  return name;
}

// The node's params (the defaults are the fields' initial values).
struct SimulatedAnnotatorOptions {
  std::vector<double> ticks;
  double simplify_px = 1.0;
  double boundary_noise_px = 0.5;
  int64_t min_area_px = 50;
  bool name_variation = true;
  std::vector<std::string> categories;
  int64_t seed = 1;
};

const ParamBinding<SimulatedAnnotatorOptions>& SimulatedAnnotatorParams() {
  static const ParamBinding<SimulatedAnnotatorOptions> b = [] {
    using O = SimulatedAnnotatorOptions;
    ParamBinding<O> p;
    p.Bind("ticks", &O::ticks, "ticks to annotate without SELECTION");
    p.Bind("simplify_px", &O::simplify_px, "polygon simplification tolerance")
        .Range(0.0, 20.0)
        .Units("px");
    p.Bind("boundary_noise_px", &O::boundary_noise_px, "sd of vertex jitter")
        .Range(0.0, 10.0)
        .Units("px");
    p.Bind("min_area_px", &O::min_area_px, "smaller regions are not drawn")
        .Range(1, 1000000)
        .Units("px");
    p.Bind("name_variation", &O::name_variation,
           "write category names loosely, as humans do");
    p.Bind("categories", &O::categories,
           "the place's category list; empty: TRUTH's");
    p.Bind("seed", &O::seed, "random seed").Range(0, 1 << 30);
    return p;
  }();
  return b;
}

class SimulatedAnnotator : public Node {
 public:
  static constexpr SideIn<InstanceTable> kTruth{"TRUTH",
                                                "ground-truth instance table"};
  static constexpr SideIn<ImageSelection> kSelection{
      "SELECTION", "images to annotate", kOptionalPort};
  static constexpr SideOut<AnnotationSet> kAnnotations{"ANNOTATIONS",
                                                       "LabelMe documents"};

  static NodeContract Contract() {
    NodeContract c("annotation/SimulatedAnnotator",
                   "Draws LabelMe polygons from ground-truth masks like a "
                   "careful human.");
    AddViewPorts(c);
    c.Input(kTruth).Input(kSelection).Output(kAnnotations);
    SimulatedAnnotatorParams().AddTo(&c.params);
    c.cacheable = true;  // rir run --resume may reuse its side outputs
    c.version = 2;       // 2: no pose interpolated across a fast turn
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const SimulatedAnnotatorOptions p =
        SimulatedAnnotatorParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    RIR_ASSIGN_OR_RETURN(const InstanceTable* truth, ctx.Input(kTruth));
    std::vector<ImageKey> keys, skipped;  // skipped: of unplaced frames
    if (ctx.IsConnected(kSelection)) {
      // Connected: a value is required (the typed Input would give nullptr).
      RIR_ASSIGN_OR_RETURN(const ImageSelection* sel,
                           ctx.Input<ImageSelection>(kSelection.name()));
      for (const ImageKey& key : sel->images) {
        if (views.Find(key) == nullptr && views.IsUnplaced(key.tick)) {
          skipped.push_back(key);
        } else {
          keys.push_back(key);
        }
      }
    } else {
      std::set<int64_t> ticks;
      for (double t : p.ticks) {
        ticks.insert(static_cast<int64_t>(t));
      }
      for (int64_t t : ticks) {
        bool found = false;
        for (const View& v : views.views) {
          if (v.key.tick == t) keys.push_back(v.key), found = true;
        }
        if (!found && views.IsUnplaced(t)) {
          for (size_t c = 0; c < views.camera_names.size(); ++c) {
            skipped.push_back(ImageKey{t, static_cast<int>(c)});
          }
        } else if (!found) {
          return InvalidArgumentError("ticks: no frame with tick " +
                                      std::to_string(t));
        }
      }
    }
    ReportSkippedImages(
        ctx, ctx.IsConnected(kSelection) ? kSelection.name() : "ticks", skipped,
        views);
    if (keys.empty()) {
      return InvalidArgumentError(
          skipped.empty()
              ? "nothing to annotate: connect SELECTION or set ticks"
              : "nothing to annotate: every image asked for is of "
                "an unplaced frame");
    }
    AnnotationSet set;
    set.camera_names = views.camera_names;
    set.categories = p.categories;
    if (set.categories.empty()) {
      std::set<std::string> names;
      for (const auto& [id, info] : truth->instances)
        names.insert(info.category);
      set.categories.assign(names.begin(), names.end());
    }
    for (const ImageKey& key : keys) {
      const View* view = views.Find(key);
      const std::string name = ImageKeyName(key, views.camera_names);
      if (view == nullptr) {
        return InvalidArgumentError("selected image " + name +
                                    " is not among the frames");
      }
      RIR_ASSIGN_OR_RETURN(ViewImages images, views.Load(*view));
      if (images.truth == nullptr) {
        return FailedPreconditionError(
            name + ": no ground-truth labels to annotate from");
      }
      RIR_ASSIGN_OR_RETURN(LabelMeDocument doc,
                           Draw(*view, *images.truth, *truth, name, p));
      ctx.AddCounter("shapes", static_cast<double>(doc.shapes.size()));
      set.images[key] = std::move(doc);
    }
    ctx.AddCounter("images", static_cast<double>(set.images.size()));
    return ctx.Emit(kAnnotations, std::move(set));
  }

 private:
  StatusOr<LabelMeDocument> Draw(const View& view, const LabelMap& labels,
                                 const InstanceTable& truth,
                                 const std::string& name,
                                 const SimulatedAnnotatorOptions& p) {
    const cv::Mat& ids = labels.ids;
    LabelMeDocument doc;
    doc.image_path = name + ".png";
    doc.image_width = ids.cols;
    doc.image_height = ids.rows;
    std::mt19937 rng(static_cast<uint32_t>(p.seed) * 7919u +
                     static_cast<uint32_t>(view.key.tick) * 31u +
                     static_cast<uint32_t>(view.key.camera));
    std::normal_distribution<double> noise(0.0, p.boundary_noise_px);
    const double min_area = static_cast<double>(p.min_area_px);
    // Instances by pixel count, largest first.
    std::map<int32_t, int> area;
    for (int r = 0; r < ids.rows; ++r) {
      const int32_t* row = ids.ptr<int32_t>(r);
      for (int c = 0; c < ids.cols; ++c) {
        if (row[c] != 0) ++area[row[c]];
      }
    }
    std::vector<std::pair<int, int32_t>> order;
    for (const auto& [id, n] : area) order.emplace_back(-n, id);
    std::sort(order.begin(), order.end());
    int group = 0;
    for (const auto& [neg_n, id] : order) {
      const InstanceInfo* info = truth.Find(id);
      if (info == nullptr) {
        return InvalidArgumentError(name + ": ground-truth id " +
                                    std::to_string(id) +
                                    " is not in the TRUTH table");
      }
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(ids == id, contours, cv::RETR_EXTERNAL,
                       cv::CHAIN_APPROX_NONE);
      const std::string label =
          p.name_variation ? VaryName(info->category, rng) : info->category;
      bool drawn = false;
      for (const std::vector<cv::Point>& contour : contours) {
        if (cv::contourArea(contour) + contour.size() / 2.0 < min_area) {
          continue;
        }
        std::vector<cv::Point> simple;
        cv::approxPolyDP(contour, simple, p.simplify_px, true);
        if (simple.size() < 3) continue;
        LabelMeShape shape;
        shape.label = label;
        shape.group_id = group;
        for (const cv::Point& q : simple) {
          shape.points.emplace_back(
              std::clamp(q.x + noise(rng), 0.0, ids.cols - 1.0),
              std::clamp(q.y + noise(rng), 0.0, ids.rows - 1.0));
        }
        doc.shapes.push_back(std::move(shape));
        drawn = true;
      }
      if (drawn) ++group;
    }
    return doc;
  }
};

}  // namespace

Status RegisterSimulatedAnnotator(NodeRegistry& registry) {
  return registry.Register<SimulatedAnnotator>();
}

}  // namespace rir::annotation
