// annotation/AssociateInstances — links the polygons of one object across
// annotated images (paper §4.4, "Instance association").
//
// Inputs:  SEQUENCE (side) rir.FrameSequence, a source's frames
//          (frame_views.h);  RIG (side) rir.Rig
//          TRAJECTORY (side, optional) world_from_base; unconnected: the
//          frames' ground-truth poses
//          ANNOTATIONS (side) rir.AnnotationSet (LabelMe, local ids)
// Outputs: ASSOCIATION (side) rir.InstanceAssociation: local -> global ids
//          per image, the global instance table
//          LABELS (side) rir.LabelMapSet: the annotated images in global ids
// Params (defaults: the options struct below and the README's table):
//          min_pixels (px) a pair needs more co-occurrences
//          max_relative_depth_diff a warped pixel counts only where its
//                     depth agrees with the target image's depth
//          unmovable (string list) categories that are not movable
//          one_to_one (bool) false: the naive baseline that accepts every
//                     pair over min_pixels
//          transfer (lookup | splat) how a's labels reach b: b's pixels
//                     looked up in a (label_lookup.h) or a forward-warped
//                     into b (warp.h; kept for the ablation)
//          path (path) folder for local_to_global.yaml; empty: not written
//          min_pixels_image_area_px (px) the image area min_pixels is
//                     stated for (by default the paper's 640x480 images):
//                     the threshold is min_pixels x (the pair's image area
//                     / this); 0 keeps min_pixels as pixels at any
//                     resolution (the paper's rule taken literally)
//          truth_report (path) with ground truth, a YAML list of the
//                     polygons not associated and why; empty: not written
// Counters (run report): global_instances, accepted_pairs and, when the
// frames carry ground-truth labels, truth_merged_ids,
// truth_unassociated_polygons and its split by cause
// (association_truth.h).
// Algorithm, per the paper: for each pair of annotated images (a, b), warp
// a's label map into b with the poses and the depths; at pixels of b whose
// point a sees with agreeing depth (lookup; splat: where the warped depth
// agrees with b's), count co-occurring (label in a, label in b) pairs whose
// canonical category names (CanonicalCategory with the set's category list) are
// equal. Go through the pairs by descending count and accept a pair if its
// count exceeds the threshold (min_pixels, scaled to the image area with
// min_pixels_image_area_px) and neither polygon group is paired yet within
// this image pair. All accepted pairs are merged by connected components
// (union-find) into global instances, numbered 1.. in order of their first
// (image, local id).
//
// Example:
//   - name: associate
//     type: annotation/AssociateInstances
//     inputs: {SEQUENCE: sequence, RIG: rig, ANNOTATIONS: annotations}
//     outputs: {ASSOCIATION: association, LABELS: annotated_labels}

#include <algorithm>
#include <numeric>
#include <set>

#include "engine/runtime/report.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/geometry/warp.h"
#include "engine/runtime/param_binding.h"
#include "plugins/annotation/annotation_nodes.h"
#include "plugins/annotation/association_truth.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/labels/label_lookup.h"

namespace rir::annotation {
namespace {

struct Annotated {
  ImageKey key;
  const View* view = nullptr;
  cv::Mat depth_m;  // a copy: the frame of the other cameras is not kept
  RasterizedLabelMe raster;
  std::map<int32_t, std::string> category;  // local id -> canonical
  // local id -> ground-truth id under most of its pixels (0: none), when
  // the frames carry ground-truth labels
  std::map<int32_t, int32_t> truth;
  int node_base = 0;  // union-find index of local id 0
};

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Union(int a, int b) {
    a = Find(a), b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

// The node's params (the defaults are the fields' initial values).
struct AssociateOptions {
  int64_t min_pixels = 50;
  double max_relative_depth_diff = 0.03;
  std::vector<std::string> unmovable = {"floor", "wall", "ceiling"};
  bool one_to_one = true;
  std::string transfer = "lookup";
  int64_t min_pixels_image_area_px = 640 * 480;
  std::string path;
  std::string truth_report;
};

const ParamBinding<AssociateOptions>& AssociateParams() {
  static const ParamBinding<AssociateOptions> b = [] {
    using O = AssociateOptions;
    ParamBinding<O> p;
    p.Bind("min_pixels", &O::min_pixels, "co-occurrences a pair must exceed")
        .Range(0, 100000000)
        .Units("px");
    p.Bind("max_relative_depth_diff", &O::max_relative_depth_diff,
           "warped vs target depth agreement")
        .Range(1e-4, 1.0);
    p.Bind("unmovable", &O::unmovable, "categories that are not movable");
    p.Bind("one_to_one", &O::one_to_one,
           "false: accept every pair over min_pixels (the naive baseline, "
           "for ablations)");
    p.Bind("transfer", &O::transfer,
           "lookup: b's points looked up in a; splat: forward warp of a "
           "into b (ablation)")
        .Choices({"lookup", "splat"});
    p.Bind("min_pixels_image_area_px", &O::min_pixels_image_area_px,
           "image area min_pixels is stated for (the paper's 640x480: "
           "307200); the threshold scales with the image's area; 0: "
           "min_pixels as is")
        .Range(0, 1000000000)
        .Units("px");
    p.Bind("path", &O::path, "folder for local_to_global.yaml")
        .OutputFolder();
    p.Bind("truth_report", &O::truth_report,
           "with ground truth: YAML of the polygons not associated and why "
           "(association_truth.h)")
        .OutputFile();
    return p;
  }();
  return b;
}

class AssociateInstances : public Node {
 public:
  static constexpr SideIn<AnnotationSet> kAnnotations{"ANNOTATIONS",
                                                      "LabelMe annotations"};
  static constexpr SideOut<InstanceAssociation> kAssociation{
      "ASSOCIATION", "local -> global ids per image"};
  static constexpr SideOut<LabelMapSet> kLabels{
      "LABELS", "annotated images in global ids"};

  static NodeContract Contract() {
    NodeContract c("annotation/AssociateInstances",
                   "Links annotated polygons across images into instances.");
    AddViewPorts(c);
    c.Input(kAnnotations);
    c.Output(kAssociation).Output(kLabels);
    AssociateParams().AddTo(&c.params);
    c.cacheable = true;  // rir run --resume may reuse its side outputs
    c.version = 2;  // 2: no pose interpolated across a fast turn
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const AssociateOptions p = AssociateParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    RIR_ASSIGN_OR_RETURN(const AnnotationSet* set, ctx.Input(kAnnotations));
    std::vector<Annotated> images;
    int num_nodes = 0;
    bool has_truth = true;
    std::vector<ImageKey> skipped;  // annotated, but the frame is unplaced
    for (const auto& [key, doc] : set->images) {
      const std::string name = ImageKeyName(key, views.camera_names);
      Annotated a;
      a.key = key;
      a.view = views.Find(key);
      if (a.view == nullptr && views.IsUnplaced(key.tick)) {
        skipped.push_back(key);
        continue;
      }
      if (a.view == nullptr) {
        return InvalidArgumentError("ANNOTATIONS: image " + name +
                                    " is not among the frames");
      }
      cv::Mat truth;
      {
        RIR_ASSIGN_OR_RETURN(ViewImages loaded, views.Load(*a.view));
        a.depth_m = loaded.image->depth;
        if (loaded.truth != nullptr) truth = loaded.truth->ids;
      }
      RIR_ASSIGN_OR_RETURN(a.raster, RasterizeLabelMe(doc, name));
      if (truth.size() == a.raster.ids.size()) {
        a.truth = MajorityTruth(a.raster.ids, truth);
      } else {
        has_truth = false;
      }
      if (a.raster.ids.cols != a.view->camera->width ||
          a.raster.ids.rows != a.view->camera->height) {
        return InvalidArgumentError("ANNOTATIONS: " + name +
                                    ": annotation size differs from camera " +
                                    a.view->camera->name);
      }
      for (const auto& [local, label] : a.raster.labels) {
        a.category[local] = CanonicalCategory(label, set->categories);
      }
      a.node_base = num_nodes;
      num_nodes += static_cast<int>(a.raster.labels.size()) + 1;
      images.push_back(std::move(a));
    }
    ReportSkippedImages(ctx, "ANNOTATIONS", skipped, views);
    UnionFind components(num_nodes);
    WarpResult warped;  // splat's scratch
    const double max_diff = p.max_relative_depth_diff;
    const int64_t min_pixels = p.min_pixels;
    const int64_t reference_area = p.min_pixels_image_area_px;
    const bool one_to_one = p.one_to_one;
    const bool lookup = p.transfer == "lookup";
    LookupOptions lookup_options;
    lookup_options.max_relative_depth_diff = max_diff;
    cv::Mat looked_up;
    std::vector<PairCount> all_counts;  // union-find nodes, for the truth
    InstanceAssociation out;
    out.camera_names = views.camera_names;
    for (size_t ia = 0; ia < images.size(); ++ia) {
      for (size_t ib = ia + 1; ib < images.size(); ++ib) {
        const Annotated& a = images[ia];
        const Annotated& b = images[ib];
        std::map<std::pair<int32_t, int32_t>, int64_t> counts;
        const cv::Mat& depth_b = b.depth_m;
        const LookupView from{a.view->camera, a.view->world_from_camera,
                              a.depth_m, cv::Mat(), a.raster.ids};
        const LookupView to{b.view->camera, b.view->world_from_camera,
                            b.depth_m, cv::Mat(), cv::Mat()};
        StatusOr<int64_t> n =
            lookup ? LookUpLabels(from, to, lookup_options, &looked_up)
                   : SplatLabels(from, to, lookup_options, &warped, &looked_up);
        if (!n.ok()) {
          return n.status().WithContext(
              ImageKeyName(a.key, views.camera_names) + " into " +
              ImageKeyName(b.key, views.camera_names));
        }
        for (int r = 0; r < depth_b.rows; ++r) {
          const int32_t* la = looked_up.ptr<int32_t>(r);
          const int32_t* lb = b.raster.ids.ptr<int32_t>(r);
          for (int c = 0; c < depth_b.cols; ++c) {
            if (la[c] == 0 || lb[c] == 0) continue;
            if (a.category.at(la[c]) != b.category.at(lb[c])) continue;
            ++counts[{la[c], lb[c]}];
          }
        }
        if (counts.empty()) continue;
        ++out.image_pairs;
        // Counts are pixels of b: the paper's 50 px of a 640x480 image are
        // a quarter as many pixels at 320x240 (README, "Association").
        const double threshold = reference_area > 0
                                     ? static_cast<double>(min_pixels) *
                                           depth_b.rows * depth_b.cols /
                                           static_cast<double>(reference_area)
                                     : static_cast<double>(min_pixels);
        std::vector<std::pair<int64_t, std::pair<int32_t, int32_t>>> sorted;
        for (const auto& [pair, n] : counts) sorted.emplace_back(-n, pair);
        std::sort(sorted.begin(), sorted.end());
        std::set<int32_t> paired_a, paired_b;
        for (const auto& [neg_n, pair] : sorted) {
          const int node_a = a.node_base + pair.first;
          const int node_b = b.node_base + pair.second;
          all_counts.push_back({node_a, node_b, -neg_n, threshold, false});
          if (static_cast<double>(-neg_n) <= threshold) continue;
          if (one_to_one &&
              (paired_a.count(pair.first) || paired_b.count(pair.second))) {
            continue;
          }
          paired_a.insert(pair.first);
          paired_b.insert(pair.second);
          components.Union(node_a, node_b);
          all_counts.back().accepted = true;
          ++out.accepted_pairs;
        }
      }
    }
    // Global ids in order of first (image, local id).
    const std::vector<std::string>& unmovable = p.unmovable;
    std::map<int, int32_t> root_to_global;
    LabelMapSet labels;
    labels.camera_names = views.camera_names;
    for (const Annotated& a : images) {
      std::map<int32_t, int32_t>& map = out.local_to_global[a.key];
      for (const auto& [local, category] : a.category) {
        const int root = components.Find(a.node_base + local);
        auto it = root_to_global.find(root);
        if (it == root_to_global.end()) {
          const int32_t id = static_cast<int32_t>(root_to_global.size()) + 1;
          it = root_to_global.emplace(root, id).first;
          InstanceInfo info;
          info.id = id;
          info.category = category;
          info.movable = std::find(unmovable.begin(), unmovable.end(),
                                   category) == unmovable.end();
          info.color_bgr = DefaultInstanceColor(id);
          out.instances.instances[id] = info;
        }
        map[local] = it->second;
      }
      cv::Mat global(a.raster.ids.size(), CV_32SC1, cv::Scalar(0));
      for (int r = 0; r < global.rows; ++r) {
        const int32_t* src = a.raster.ids.ptr<int32_t>(r);
        int32_t* dst = global.ptr<int32_t>(r);
        for (int c = 0; c < global.cols; ++c) {
          if (src[c] != 0) dst[c] = map.at(src[c]);
        }
      }
      labels.ids[a.key] = global;
    }
    labels.instances = out.instances;
    if (has_truth && !images.empty()) {
      RIR_RETURN_IF_ERROR(JudgeWithTruth(images, out, all_counts, ctx));
    }
    ctx.AddCounter("global_instances",
                   static_cast<double>(out.instances.instances.size()));
    ctx.AddCounter("accepted_pairs", static_cast<double>(out.accepted_pairs));
    const std::string& dir = p.path;
    if (!dir.empty()) {
      RIR_RETURN_IF_ERROR(
          WriteLocalToGlobal(out, dir + "/local_to_global.yaml"));
    }
    RIR_RETURN_IF_ERROR(ctx.Emit(kLabels, std::move(labels)));
    return ctx.Emit(kAssociation, std::move(out));
  }

 private:
  // The truth counters, and with `truth_report` the list of polygons not
  // associated (association_truth.h).
  static Status JudgeWithTruth(const std::vector<Annotated>& images,
                               const InstanceAssociation& association,
                               std::vector<PairCount> counts,
                               NodeContext& ctx) {
    std::vector<TruthPolygon> polygons;
    std::vector<int32_t> global_of;
    std::map<int, int> polygon_of_node;
    for (const Annotated& a : images) {
      std::map<int32_t, int64_t> pixels;
      for (int r = 0; r < a.raster.ids.rows; ++r) {
        const int32_t* l = a.raster.ids.ptr<int32_t>(r);
        for (int c = 0; c < a.raster.ids.cols; ++c) pixels[l[c]] += l[c] != 0;
      }
      for (const auto& [local, global] :
           association.local_to_global.at(a.key)) {
        polygon_of_node[a.node_base + local] =
            static_cast<int>(polygons.size());
        auto t = a.truth.find(local);
        polygons.push_back({a.key, local, a.category.at(local),
                            t == a.truth.end() ? 0 : t->second, pixels[local]});
        global_of.push_back(global);
      }
    }
    for (PairCount& pc : counts) {
      pc.a = polygon_of_node.at(pc.a);
      pc.b = polygon_of_node.at(pc.b);
    }
    const TruthSummary summary =
        JudgeAssociation(polygons, global_of, counts, association.camera_names);
    AddTruthCounters(summary, ctx);
    const std::string path =
        AssociateParams().Apply(ctx.params()).truth_report;
    if (path.empty()) return Status::Ok();
    return WriteFileAtomically(path, summary.report_yaml);
  }
};

}  // namespace

Status RegisterAssociateInstances(NodeRegistry& registry) {
  return registry.Register<AssociateInstances>();
}

}  // namespace rir::annotation
