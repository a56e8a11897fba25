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
//          max_normal_angle_deg (deg) and where the two images' surface
//                     normals there agree (label_lookup.h; 180: off)
//          source_facing (bool) and where b's camera is not behind the
//                     surface a saw (label_lookup.h)
//          unmovable (string list) categories that are not movable
//          min_seen_share (lookup) a pair's count is also at least this
//                     share of b's polygon pixels whose points a sees
//          one_to_one (bool) false: the naive baseline that accepts every
//                     pair over min_pixels
//          one_per_image (bool) false: join every accepted pair, even when
//                     that makes two polygon groups of one image one object
//          transfer (lookup | splat) how a's labels reach b: b's pixels
//                     looked up in a (label_lookup.h) or a forward-warped
//                     into b (warp.h; kept for the ablation)
//          path (path) folder for local_to_global.yaml; empty: not written
//          min_pixels_image_area_px (px) the image area min_pixels is
//                     stated for (by default the paper's 640x480 images):
//                     the threshold is min_pixels x (the pair's image area
//                     / this); 0 keeps min_pixels as pixels at any
//                     resolution (the paper's rule taken literally)
//          truth_report (path) with ground truth, a YAML map of the
//                     polygons not associated and why and of the accepted
//                     pairs that joined two objects; empty: not written
// Counters (run report): global_instances, accepted_pairs, refused_pairs
// (accepted by their image pair, refused by one_per_image) and, when the
// frames carry ground-truth labels, truth_merged_ids, truth_wrong_links,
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
// Beyond the paper, three guards against one wrong pair merging objects
// through the chain of the union (the meeting place's rooms share walls
// with no thickness, so a room's wall and the next room's face of it have
// the same depth; plugins/annotation/README.md, "Association"): the
// source facing and normal tests of the lookup; the seen share (a pair whose
// count is a sliver of what a sees of b's polygon: points just behind a corner,
// or the few of a far wall's other face whose noisy normals pass the facing
// test); and the union from the strongest pair (count over threshold)
// down, refusing a join that would make two polygon groups of one image
// one object, since the annotator drew them as two.
//
// Example:
//   - name: associate
//     type: annotation/AssociateInstances
//     inputs: {SEQUENCE: sequence, RIG: rig, ANNOTATIONS: annotations}
//     outputs: {ASSOCIATION: association, LABELS: annotated_labels}

#include <algorithm>
#include <numeric>
#include <set>

#include "engine/runtime/param_binding.h"
#include "engine/runtime/report.h"
#include "engine/vision/geometry/surface_normals.h"
#include "engine/vision/geometry/warp.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/labels/label_lookup.h"
#include "plugins/annotation/annotation_nodes.h"
#include "plugins/annotation/association_truth.h"

namespace rir::annotation {
namespace {

struct Annotated {
  ImageKey key;
  const View* view = nullptr;
  cv::Mat depth_m;  // a copy: the frame of the other cameras is not kept
  cv::Mat normals;  // SurfaceNormals of depth_m, once per image
  RasterizedLabelMe raster;
  std::map<int32_t, std::string> category;  // local id -> canonical
  // local id -> ground-truth id under most of its pixels (0: none), when
  // the frames carry ground-truth labels
  std::map<int32_t, int32_t> truth;
  int node_base = 0;  // union-find index of local id 0
};

// Union-find over polygon groups that never joins two groups of one image:
// the annotator drew them as two objects, so no chain of pairs through
// other images may make them one (a wall seen from the next room through a
// thin partition, a floor's edge at a door). Each root keeps the sorted
// images of its component.
class ImageConstrainedUnionFind {
 public:
  // image_of[node]: the annotated image the node belongs to.
  explicit ImageConstrainedUnionFind(const std::vector<int>& image_of)
      : parent_(image_of.size()), images_(image_of.size()) {
    std::iota(parent_.begin(), parent_.end(), 0);
    for (size_t i = 0; i < image_of.size(); ++i) images_[i] = {image_of[i]};
  }
  int Find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // Joins the components of a and b unless they hold groups of one image;
  // returns false when refused.
  bool Union(int a, int b) {
    a = Find(a), b = Find(b);
    if (a == b) return true;
    std::vector<int>& ia = images_[a];
    std::vector<int>& ib = images_[b];
    std::vector<int> both;
    both.reserve(ia.size() + ib.size());
    std::merge(ia.begin(), ia.end(), ib.begin(), ib.end(),
               std::back_inserter(both));
    if (std::adjacent_find(both.begin(), both.end()) != both.end()) {
      return false;
    }
    const int root = std::min(a, b), child = std::max(a, b);
    parent_[child] = root;
    images_[root] = std::move(both);
    images_[child].clear();
    images_[child].shrink_to_fit();
    return true;
  }

 private:
  std::vector<int> parent_;
  std::vector<std::vector<int>> images_;
};

// The node's params (the defaults are the fields' initial values).
struct AssociateOptions {
  int64_t min_pixels = 50;
  double max_relative_depth_diff = 0.03;
  double max_normal_angle_deg = 90.0;
  bool source_facing = true;
  double min_seen_share = 0.5;
  std::vector<std::string> unmovable = {"floor", "wall", "ceiling"};
  bool one_to_one = true;
  bool one_per_image = true;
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
    p.Bind("max_normal_angle_deg", &O::max_normal_angle_deg,
           "largest angle between the two views' surface normals at a "
           "co-occurring pixel; 180: no normal test")
        .Range(1.0, 180.0)
        .Units("deg");
    p.Bind("source_facing", &O::source_facing,
           "also the facing test with the roles swapped: the second image's "
           "camera must not lie behind the surface the first saw");
    p.Bind("min_seen_share", &O::min_seen_share,
           "lookup: a pair's count must also be this share of the second "
           "polygon's pixels whose points the first image sees (depth "
           "agrees); 0: off")
        .Range(0.0, 1.0);
    p.Bind("unmovable", &O::unmovable, "categories that are not movable");
    p.Bind("one_to_one", &O::one_to_one,
           "false: accept every pair over min_pixels (the naive baseline, "
           "for ablations)");
    p.Bind("one_per_image", &O::one_per_image,
           "never join two polygon groups of one image into one instance; "
           "false: the paper's plain union of all accepted pairs (ablation)");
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
    p.Bind("path", &O::path, "folder for local_to_global.yaml").OutputFolder();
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
    c.version = 2;       // 2: no pose interpolated across a fast turn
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
        a.normals = SurfaceNormals(*a.view->camera, a.depth_m);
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
    std::vector<int> image_of(static_cast<size_t>(num_nodes));
    for (size_t i = 0; i < images.size(); ++i) {
      const int end =
          i + 1 < images.size() ? images[i + 1].node_base : num_nodes;
      for (int n = images[i].node_base; n < end; ++n) {
        image_of[static_cast<size_t>(n)] = static_cast<int>(i);
      }
    }
    if (!p.one_per_image) {  // every node its own image: no constraint
      std::iota(image_of.begin(), image_of.end(), 0);
    }
    ImageConstrainedUnionFind components(image_of);
    // Pairs accepted per image pair, joined afterwards from the strongest
    // (count over its threshold) down, so that a weak pair is the one
    // refused when two chains would join two groups of one image.
    struct Link {
      double strength;
      size_t count_index;
    };
    std::vector<Link> links;
    WarpResult warped;  // splat's scratch
    const double max_diff = p.max_relative_depth_diff;
    const int64_t min_pixels = p.min_pixels;
    const int64_t reference_area = p.min_pixels_image_area_px;
    const bool one_to_one = p.one_to_one;
    const bool lookup = p.transfer == "lookup";
    LookupOptions lookup_options;
    lookup_options.max_relative_depth_diff = max_diff;
    lookup_options.max_normal_angle_deg = p.max_normal_angle_deg;
    lookup_options.source_facing = p.source_facing;
    cv::Mat looked_up, depth_agrees;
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
                              a.depth_m,      cv::Mat(),
                              a.raster.ids,   a.normals};
        const LookupView to{b.view->camera, b.view->world_from_camera,
                            b.depth_m,      cv::Mat(),
                            cv::Mat(),      b.normals};
        StatusOr<int64_t> n =
            lookup ? LookUpLabels(from, to, lookup_options, &looked_up,
                                  &depth_agrees)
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
        // Per polygon of b, its pixels whose points a sees (only for the
        // pairs with counts: most of a place's image pairs have none).
        std::map<int32_t, int64_t> seen_of_b;
        for (int r = 0; lookup && r < depth_b.rows; ++r) {
          const uint8_t* seen = depth_agrees.ptr<uint8_t>(r);
          const int32_t* lb = b.raster.ids.ptr<int32_t>(r);
          for (int c = 0; c < depth_b.cols; ++c) {
            if (seen[c] != 0 && lb[c] != 0) ++seen_of_b[lb[c]];
          }
        }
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
          // Most of what a sees of b's polygon must carry a's label: a
          // count from the few pixels of a wall's far face whose noisy
          // normals pass both facing tests is a small share of it.
          if (lookup && static_cast<double>(-neg_n) <
                            p.min_seen_share *
                                static_cast<double>(seen_of_b[pair.second])) {
            all_counts.back().below_seen_share = true;
            continue;
          }
          if (one_to_one &&
              (paired_a.count(pair.first) || paired_b.count(pair.second))) {
            continue;
          }
          paired_a.insert(pair.first);
          paired_b.insert(pair.second);
          links.push_back(
              {static_cast<double>(-neg_n) / std::max(threshold, 1.0),
               all_counts.size() - 1});
        }
      }
    }
    std::stable_sort(
        links.begin(), links.end(),
        [](const Link& x, const Link& y) { return x.strength > y.strength; });
    int64_t refused = 0;
    for (const Link& link : links) {
      PairCount& pc = all_counts[link.count_index];
      if (components.Union(pc.a, pc.b)) {
        pc.accepted = true;
        ++out.accepted_pairs;
      } else {
        pc.refused = true;
        ++refused;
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
    ctx.AddCounter("refused_pairs", static_cast<double>(refused));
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
    const std::string path = AssociateParams().Apply(ctx.params()).truth_report;
    if (path.empty()) return Status::Ok();
    return WriteFileAtomically(path, summary.report_yaml);
  }
};

}  // namespace

Status RegisterAssociateInstances(NodeRegistry& registry) {
  return registry.Register<AssociateInstances>();
}

}  // namespace rir::annotation
