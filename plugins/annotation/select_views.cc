// annotation/SelectViews — greedy choice of the images humans annotate
// (paper §4.4, "View selection").
//
// Inputs:  FRAMES (stream, collected) rir.RigFrame;  RIG (side) rir.Rig
//          TRAJECTORY (side, optional) world_from_base; unconnected: the
//          frames' ground-truth poses
// Outputs: SELECTION (side) rir.ImageSelection: images in pick order, the
//          surface voxels covered after each pick, the total coverable
// Params:  voxel_size_m (m, default 0.01) grid resolution
//          min_points (default 6) a surface voxel holds at least this many
//                     points ("more than five")
//          min_gain_voxels (default 1) stop when the best image adds fewer
//          max_views (default 0 = no limit)
//          stop_at_coverage (0..1, default 1) stop once this fraction of
//                     the surface voxels all images see is covered: the
//                     last picks of a greedy cover add a few voxels each
//                     (sensor noise, grazing views), so 0.99 saves many
//                     images for 1 % of the surface
//          pixel_stride (px, default 1) use every n-th pixel per axis
//          top_view_path (path, default "") PNG of trajectory, picks, coverage
// The algorithm: every image's depth, back-projected with its pose, adds
// points to a VoxelGrid; voxels with >= min_points points are the surface.
// Each round picks the image (any camera, any tick) that turns the most
// surface voxels from unseen to seen, until no image adds min_gain_voxels.
// Gains only shrink as coverage grows (submodular), so a lazy priority queue
// re-evaluates only the top candidate: same picks as the naive loop, ties
// going to the smaller (tick, camera).
//
// Example:
//   - name: select
//     type: annotation/SelectViews
//     inputs: {FRAMES: frames, RIG: rig}
//     outputs: {SELECTION: selected}
//     params: {top_view_path: "${output}/selection.png"}

#include <cmath>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "engine/vision/camera_model.h"
#include "engine/vision/voxel_grid.h"
#include "plugins/annotation/annotation_nodes.h"
#include "plugins/annotation/frame_views.h"
#include "plugins/annotation/top_view.h"

namespace rir::annotation {
namespace {

std::vector<Eigen::Vector3d> WorldPoints(const View& view,
                                         const RgbdImage& image, int stride) {
  std::vector<Eigen::Vector3d> points;
  const cv::Mat& depth = image.depth;
  const Camera& cam = *view.camera;
  for (int v = 0; v < depth.rows; v += stride) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; u += stride) {
      const double d = row[u];
      if (!(d > 0.0) || d < cam.depth_min_m || d > cam.depth_max_m) continue;
      points.push_back(view.world_from_camera * BackProject(cam, u, v, d));
    }
  }
  return points;
}

class SelectViews : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("annotation/SelectViews",
                   "Greedy fewest images that see every surface voxel.");
    AddViewPorts(c);
    c.Output(SidePort<ImageSelection>("SELECTION", "images to annotate"));
    c.params.Double("voxel_size_m", 0.01, "voxel grid resolution")
        .Range(1e-4, 10.0)
        .Units("m");
    c.params.Int("min_points", 6, "points a surface voxel holds at least")
        .Range(1, 1000000);
    c.params.Int("min_gain_voxels", 1, "stop when no image adds this many")
        .Range(1, 1000000000)
        .Units("voxels");
    c.params.Int("max_views", 0, "stop after this many picks; 0: no limit")
        .Range(0, 1000000);
    c.params
        .Double("stop_at_coverage", 1.0,
                "stop once this fraction of the coverable surface is seen")
        .Range(1e-6, 1.0);
    c.params.Int("pixel_stride", 1, "use every n-th pixel per axis")
        .Range(1, 64)
        .Units("px");
    c.params.Path("top_view_path", "", "PNG of trajectory, picks, coverage");
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const Params& p = ctx.params();
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    if (views.views.empty()) return InvalidArgumentError("FRAMES is empty");
    RIR_ASSIGN_OR_RETURN(VoxelGrid grid,
                         VoxelGrid::Create(p.GetDouble("voxel_size_m")));
    const int stride = static_cast<int>(p.GetInt("pixel_stride"));
    std::vector<std::vector<VoxelKey>> keys_of(views.views.size());
    for (size_t i = 0; i < views.views.size(); ++i) {
      RIR_ASSIGN_OR_RETURN(ViewImages images, views.Load(views.views[i]));
      std::vector<Eigen::Vector3d> points =
          WorldPoints(views.views[i], *images.image, stride);
      grid.InsertPoints(points);
      std::vector<VoxelKey>& keys = keys_of[i];
      keys.reserve(points.size());
      for (const Eigen::Vector3d& x : points) {
        VoxelKey k;
        if (grid.KeyOf(x, &k)) keys.push_back(k);
      }
      // Only which voxels an image sees matters, not how often: distinct
      // keys keep memory at one entry per voxel and image.
      std::sort(keys.begin(), keys.end());
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      keys.shrink_to_fit();
    }
    // Surface voxels get dense indices; each image keeps the distinct ones.
    const int min_points = static_cast<int>(p.GetInt("min_points"));
    std::unordered_map<VoxelKey, int32_t, VoxelKeyHash> index;
    std::vector<VoxelKey> surface;
    for (const auto& [key, cell] : grid.cells()) {
      if (cell.num_points >= min_points) {
        index.emplace(key, static_cast<int32_t>(surface.size()));
        surface.push_back(key);
      }
    }
    std::vector<std::vector<int32_t>> sees(views.views.size());
    std::vector<uint8_t> seen(surface.size(), 0);
    for (size_t i = 0; i < keys_of.size(); ++i) {
      for (const VoxelKey& k : keys_of[i]) {
        auto it = index.find(k);
        if (it != index.end()) sees[i].push_back(it->second);
      }
      std::sort(sees[i].begin(), sees[i].end());
      sees[i].erase(std::unique(sees[i].begin(), sees[i].end()), sees[i].end());
      for (int32_t s : sees[i]) seen[s] = 1;
      keys_of[i] = {};
    }
    ImageSelection selection;
    for (uint8_t s : seen) selection.total_surface_voxels += s;
    std::fill(seen.begin(), seen.end(), 0);

    // Lazy greedy: (gain, -index) max-heap with possibly stale gains.
    std::priority_queue<std::pair<int64_t, int64_t>> heap;
    for (size_t i = 0; i < sees.size(); ++i) {
      heap.emplace(static_cast<int64_t>(sees[i].size()),
                   -static_cast<int64_t>(i));
    }
    const int64_t min_gain = p.GetInt("min_gain_voxels");
    const int64_t max_views = p.GetInt("max_views");
    // Coverage counted in voxels, compared without rounding surprises.
    const int64_t enough = static_cast<int64_t>(
        std::ceil(p.GetDouble("stop_at_coverage") *
                  static_cast<double>(selection.total_surface_voxels)));
    int64_t covered = 0;
    std::vector<size_t> picked;
    while (!heap.empty()) {
      if (max_views > 0 && static_cast<int64_t>(picked.size()) >= max_views) {
        break;
      }
      if (covered >= enough) break;
      auto [stale_gain, neg_i] = heap.top();
      heap.pop();
      const size_t i = static_cast<size_t>(-neg_i);
      int64_t gain = 0;
      for (int32_t s : sees[i]) gain += seen[s] == 0;
      if (gain < stale_gain && !heap.empty() &&
          std::make_pair(gain, neg_i) < heap.top()) {
        heap.emplace(gain, neg_i);  // someone else may be better now
        continue;
      }
      if (gain < min_gain) break;
      for (int32_t s : sees[i]) seen[s] = 1;
      covered += gain;
      picked.push_back(i);
      selection.images.push_back(views.views[i].key);
      selection.covered_after.push_back(covered);
    }
    ctx.AddCounter("surface_voxels",
                   static_cast<double>(selection.total_surface_voxels));
    ctx.AddCounter("selected_images",
                   static_cast<double>(selection.images.size()));
    const std::string& png = p.GetString("top_view_path");
    if (!png.empty()) {
      std::vector<Eigen::Vector3d> centres;
      std::vector<uint8_t> centre_seen;
      for (size_t s = 0; s < surface.size(); ++s) {
        centres.push_back(grid.Center(surface[s]));
        centre_seen.push_back(seen[s]);
      }
      RIR_RETURN_IF_ERROR(
          WriteTopView(views, picked, centres, centre_seen, png));
    }
    return ctx.Emit("SELECTION", std::move(selection));
  }
};

}  // namespace

Status RegisterSelectViews(NodeRegistry& registry) {
  return registry.Register<SelectViews>();
}

}  // namespace rir::annotation
