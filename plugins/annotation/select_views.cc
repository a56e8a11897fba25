// annotation/SelectViews — greedy choice of the images humans annotate
// (paper §4.4, "View selection").
//
// Inputs:  SEQUENCE (side) rir.FrameSequence, a source's frames
//          (frame_views.h);  RIG (side) rir.Rig
//          TRAJECTORY (side, optional) world_from_base; unconnected: the
//          frames' ground-truth poses
// Outputs: SELECTION (side) rir.ImageSelection: images in pick order, the
//          surface voxels covered after each pick, the total coverable
//          ARTIFACTS (side) rir.Artifacts: the record of the top view
//          (kind top_view) once it is written; none without top_view_path
// Params (defaults: the options struct below and the README's table):
//          voxel_size_m (m) grid resolution
//          min_points (1..255) a surface voxel holds at least this many
//                     points of the fused depth (the paper: "more than five")
//          max_depth_diff_m (m), max_relative_depth_diff: a voxel is seen
//                     where the image's depth agrees with the voxel
//                     centre's within
//                     max(max_depth_diff_m, max_relative_depth_diff * z)
//          max_view_angle_deg (deg) seen: the image's surface normal there
//                     is within this angle of the ray; 90: off
//          drop_seen_through (bool) a voxel that more images look through
//                     than see is free space, not surface
//          min_gain_voxels stop when the best image adds fewer
//          max_views stop after this many picks; 0: no limit
//          stop_at_coverage (0..1) stop once this fraction of
//                     the surface voxels all images see is covered: the
//                     last picks of a greedy cover add a few voxels each
//                     (sensor noise, grazing views), so 0.99 saves many
//                     images for 1 % of the surface
//          pixel_stride (px) back-project every n-th pixel per axis into
//                     the surface (pass 1 only)
//          top_view_path (path) PNG of trajectory, picks, coverage; empty:
//                     none
// The algorithm, in two passes over the images (each frame is loaded once
// per pass, so memory does not grow with the images' size or number beyond
// one seen set of a few KiB per image):
//  1. every image's depth, back-projected with its pose, adds points to a
//     grid of voxel_size_m; voxels with >= min_points points are the surface;
//  2. every image's seen set: the surface voxels whose centre projects into
//     it, lies in its depth range and agrees with its depth there (not
//     occluded, not looked through), see visibility.h.
// Then each round picks the image (any camera, any tick) that turns the most
// surface voxels from unseen to seen, until no image adds min_gain_voxels.
// Gains only shrink as coverage grows (submodular), so a lazy priority queue
// re-evaluates only the top candidate: same picks as the naive loop, ties
// going to the smaller (tick, camera).
//
// Example:
//   - name: select
//     type: annotation/SelectViews
//     inputs: {SEQUENCE: sequence, RIG: rig}
//     outputs: {SELECTION: selected, ARTIFACTS: top_view_file}
//     params: {top_view_path: "${output}/top_view.png"}

#include <cmath>
#include <queue>
#include <string>
#include <utility>

#include "engine/runtime/param_binding.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/labels/visibility.h"
#include "plugins/annotation/annotation_nodes.h"
#include "plugins/annotation/top_view.h"

namespace rir::annotation {
namespace {

std::string Name(const FrameViews& views, const View& view) {
  return "tick " + std::to_string(view.key.tick) + ", camera " +
         views.camera_names[view.key.camera];
}

// The node's params (the defaults are the fields' initial values).
struct SelectViewsOptions {
  double voxel_size_m = 0.01;
  int min_points = 6;
  VisibilityOptions visibility;
  bool drop_seen_through = true;
  int64_t min_gain_voxels = 1;
  int64_t max_views = 0;
  double stop_at_coverage = 1.0;
  int pixel_stride = 1;
  std::string top_view_path;
};

const ParamBinding<SelectViewsOptions>& SelectViewsParams() {
  static const ParamBinding<SelectViewsOptions> b = [] {
    using O = SelectViewsOptions;
    using V = VisibilityOptions;
    ParamBinding<O> p;
    p.Bind("voxel_size_m", &O::voxel_size_m, "voxel grid resolution")
        .Range(1e-4, 10.0)
        .Units("m");
    p.Bind("min_points", &O::min_points,
           "points a surface voxel holds at least")
        .Range(1, 255);
    p.Bind("max_depth_diff_m", Field(&O::visibility, &V::max_depth_diff_m),
           "seen: image depth and voxel depth agree within this")
        .Range(0.0, 10.0)
        .Units("m");
    p.Bind("max_relative_depth_diff",
           Field(&O::visibility, &V::max_relative_depth_diff),
           "seen: or within this fraction of the voxel's depth")
        .Range(0.0, 1.0);
    p.Bind("max_view_angle_deg", Field(&O::visibility, &V::max_view_angle_deg),
           "seen: surface normal within this angle of the ray; 90: off")
        .Range(1.0, 90.0)
        .Units("deg");
    p.Bind("drop_seen_through", &O::drop_seen_through,
           "drop voxels more images look through than see");
    p.Bind("min_gain_voxels", &O::min_gain_voxels,
           "stop when no image adds this many")
        .Range(1, 1000000000)
        .Units("voxels");
    p.Bind("max_views", &O::max_views,
           "stop after this many picks; 0: no limit")
        .Range(0, 1000000);
    p.Bind("stop_at_coverage", &O::stop_at_coverage,
           "stop once this fraction of the coverable surface is seen")
        .Range(1e-6, 1.0);
    p.Bind("pixel_stride", &O::pixel_stride,
           "back-project every n-th pixel per axis")
        .Range(1, 64)
        .Units("px");
    p.Bind("top_view_path", &O::top_view_path,
           "PNG of trajectory, picks, coverage")
        .OutputFile();
    return p;
  }();
  return b;
}

class SelectViews : public Node {
 public:
  static constexpr SideOut<ImageSelection> kSelection{"SELECTION",
                                                      "images to annotate"};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS", "the top view's record, once written"};

  static NodeContract Contract() {
    NodeContract c("annotation/SelectViews",
                   "Greedy fewest images that see every surface voxel.");
    AddViewPorts(c);
    c.Output(kSelection);
    c.Output(kArtifacts.Spec().Artifacts({"top_view"}));
    SelectViewsParams().AddTo(&c.params);
    c.cacheable = true;  // rir run --resume may reuse its side outputs
    c.version = 2;       // 2: no pose interpolated across a fast turn
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const SelectViewsOptions p = SelectViewsParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    if (views.views.empty()) return InvalidArgumentError("SEQUENCE is empty");
    RIR_ASSIGN_OR_RETURN(SurfaceGrid grid, SurfaceGrid::Create(p.voxel_size_m));
    const int stride = p.pixel_stride;
    for (const View& view : views.views) {  // pass 1: the surface
      RIR_ASSIGN_OR_RETURN(ViewImages images, views.Load(view));
      Status added = grid.AddDepth(*view.camera, view.world_from_camera,
                                   images.image->depth, stride);
      if (!added.ok()) return added.WithContext(Name(views, view));
    }
    grid.Finalize(p.min_points);

    const VisibilityOptions& options = p.visibility;
    const size_t num_bits = grid.num_words() * 64;
    Votes votes;
    votes.seen.assign(num_bits, 0);
    votes.through.assign(num_bits, 0);
    std::vector<VisibleSet> sees;
    sees.reserve(views.views.size());
    for (const View& view : views.views) {  // pass 2: who sees what
      RIR_ASSIGN_OR_RETURN(ViewImages images, views.Load(view));
      StatusOr<VisibleSet> set =
          grid.Visible(*view.camera, view.world_from_camera,
                       images.image->depth, options, &votes);
      if (!set.ok()) return set.status().WithContext(Name(views, view));
      sees.push_back(std::move(set).value());
    }
    // Dropped voxels start out "seen": they never add to a gain.
    std::vector<uint64_t> seen(grid.num_words(), 0);
    int64_t dropped = 0;
    if (p.drop_seen_through) {
      for (size_t b = 0; b < num_bits; ++b) {
        if (votes.through[b] > votes.seen[b]) {
          seen[b / 64] |= uint64_t{1} << (b % 64);
          ++dropped;
        }
      }
    }
    votes = {};
    const std::vector<uint64_t> dropped_bits = seen;
    std::vector<uint64_t> coverable = seen;
    for (const VisibleSet& set : sees) grid.Mark(set, &coverable);
    ImageSelection selection;
    for (size_t w = 0; w < coverable.size(); ++w) {
      selection.total_surface_voxels +=
          __builtin_popcountll(coverable[w] & ~dropped_bits[w]);
    }

    // Lazy greedy: (gain, -index) max-heap with possibly stale gains.
    std::priority_queue<std::pair<int64_t, int64_t>> heap;
    for (size_t i = 0; i < sees.size(); ++i) {
      heap.emplace(grid.CountNew(sees[i], seen), -static_cast<int64_t>(i));
    }
    const int64_t min_gain = p.min_gain_voxels;
    const int64_t max_views = p.max_views;
    // Coverage counted in voxels, compared without rounding surprises.
    const int64_t enough = static_cast<int64_t>(
        std::ceil(p.stop_at_coverage *
                  static_cast<double>(selection.total_surface_voxels)));
    int64_t covered = 0, evaluations = 0;
    std::vector<size_t> picked;
    while (!heap.empty()) {
      if (max_views > 0 && static_cast<int64_t>(picked.size()) >= max_views) {
        break;
      }
      if (covered >= enough) break;
      auto [stale_gain, neg_i] = heap.top();
      heap.pop();
      const size_t i = static_cast<size_t>(-neg_i);
      const int64_t gain = grid.CountNew(sees[i], seen);
      ++evaluations;
      if (gain < stale_gain && !heap.empty() &&
          std::make_pair(gain, neg_i) < heap.top()) {
        heap.emplace(gain, neg_i);  // someone else may be better now
        continue;
      }
      if (gain < min_gain) break;
      grid.Mark(sees[i], &seen);
      covered += gain;
      picked.push_back(i);
      selection.images.push_back(views.views[i].key);
      selection.covered_after.push_back(covered);
    }
    ctx.AddCounter("surface_voxels",
                   static_cast<double>(grid.num_surface_voxels()));
    ctx.AddCounter("coverable_voxels",
                   static_cast<double>(selection.total_surface_voxels));
    ctx.AddCounter("dropped_seen_through_voxels", static_cast<double>(dropped));
    ctx.AddCounter("gain_evaluations", static_cast<double>(evaluations));
    ctx.AddCounter("selected_images",
                   static_cast<double>(selection.images.size()));
    const std::string& png = p.top_view_path;
    ArtifactList files;
    if (!png.empty()) {
      // The coverable surface: green where the picks see it, red where not.
      std::vector<Eigen::Vector3d> centres;
      std::vector<uint8_t> centre_seen;
      auto bit = [](const std::vector<uint64_t>& v, size_t b) {
        return (v[b / 64] >> (b % 64)) & 1;
      };
      grid.ForEachSurfaceVoxel([&](const Eigen::Vector3d& c, size_t b) {
        if (!bit(coverable, b) || bit(dropped_bits, b)) return;
        centres.push_back(c);
        centre_seen.push_back(static_cast<uint8_t>(bit(seen, b)));
      });
      RIR_RETURN_IF_ERROR(
          WriteTopView(views, picked, centres, centre_seen, png));
      files.items.push_back({"top_view", png, false,
                             "top view of trajectory, selected views, coverage",
                             "annotation/SelectViews", -1});
    }
    RIR_RETURN_IF_ERROR(ctx.Emit(kArtifacts, std::move(files)));
    return ctx.Emit(kSelection, std::move(selection));
  }
};

}  // namespace

Status RegisterSelectViews(NodeRegistry& registry) {
  return registry.Register<SelectViews>();
}

}  // namespace rir::annotation
