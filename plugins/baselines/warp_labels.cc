// baselines/WarpTrainingLabels — the paper's "bg+fgwarp" baseline
// (Table 2): every overlapping training image's labels warped into the test
// view with the test pose, kept where depth and colour agree, majority
// vote; nothing is assumed to have moved.
//
// Inputs:  SEQUENCE, RIG, TRAJECTORY? the test frames (frame_views.h;
//          unconnected TRAJECTORY: their ground-truth poses)
//          TRAIN_SEQUENCE, TRAIN_RIG, TRAIN_TRAJECTORY?, TRAIN_LABELS?,
//          TRAIN_INSTANCES? the training images and labels (training_set.h)
// Outputs: ARTIFACTS (side) rir.Artifacts: OUTPUT/labels, OUTPUT/
//          instances.yaml (the training instance table)
// Params:  output_dir; max_sources (the most overlapping training images
//          warped per test image); min_shared_voxels; max_relative_depth_diff,
//          max_color_diff, min_votes (as annotation/PropagateLabels, whose
//          transfer and vote this is: label_lookup.h); voxel_size_m,
//          pixel_stride, cache_images (training_set.h).
// The transfer is LookUpLabels: each test pixel's 3D point looked up in the
// training image, so a moved object's new place (training saw what is
// behind it) and a new object in front of known surfaces fail the depth
// test and stay unlabelled; a relit surface fails the colour test. Test
// images are processed in order so that consecutive ones reuse the cached
// training images; the transfers of one test image run in parallel.

#include <opencv2/core/utility.hpp>

#include "engine/runtime/param_binding.h"
#include "engine/vision/geometry/surface_normals.h"
#include "engine/vision/labels/label_lookup.h"
#include "engine/vision/labels/label_vote_params.h"
#include "plugins/baselines/baselines_nodes.h"
#include "plugins/baselines/training_set.h"

namespace rir::baselines {
namespace {

struct WarpOptions {
  TrainingSetOptions train;
  LookupOptions lookup;
  int max_sources = 60;
  int64_t min_shared_voxels = 1;
  int min_votes = 1;
  std::string output_dir;
};

const ParamBinding<WarpOptions>& WarpParams() {
  static const ParamBinding<WarpOptions> b = [] {
    using O = WarpOptions;
    ParamBinding<O> p;
    BindTrainingParams(p, &O::train);
    p.Bind("max_sources", &O::max_sources,
           "most overlapping training images warped per test image")
        .Range(1, 100000);
    p.Bind("min_shared_voxels", &O::min_shared_voxels,
           "overlap a training image needs to be warped")
        .Range(1, 1000000000);
    BindLabelVoteParams(p, &O::lookup, &O::min_votes);
    p.Bind("output_dir", &O::output_dir,
           "folder of labels/<camera>/NNNNNN.png and instances.yaml")
        .OutputFolder();
    return p;
  }();
  return b;
}

class WarpTrainingLabels : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("baselines/WarpTrainingLabels",
                   "bg+fgwarp: overlapping training labels warped into the "
                   "test view, majority vote.");
    AddBaselinePorts(c);
    WarpParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const WarpOptions p = WarpParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(BaselineRun run,
                         OpenBaselineRun(ctx, p.train, p.output_dir,
                                         "baselines/WarpTrainingLabels"));
    const FrameViews& test = run.test;
    TrainingSet* train = run.train.get();
    int64_t labelled = 0, sources_used = 0;
    for (const View& view : test.views) {
      RIR_ASSIGN_OR_RETURN(ViewImages images, test.Load(view));
      std::vector<KeyframeOverlap> overlap = train->Overlapping(
          *view.camera, view.world_from_camera, p.min_shared_voxels,
          static_cast<size_t>(p.max_sources));
      // Decode (or take from the cache) first, in training order, then
      // transfer in parallel.
      std::sort(overlap.begin(), overlap.end(),
                [](const KeyframeOverlap& a, const KeyframeOverlap& b) {
                  return a.frame < b.frame;
                });
      std::vector<std::shared_ptr<const TrainingImage>> sources;
      for (const KeyframeOverlap& o : overlap) {
        RIR_ASSIGN_OR_RETURN(std::shared_ptr<const TrainingImage> image,
                             train->Get(o.frame));
        sources.push_back(std::move(image));
      }
      std::vector<cv::Mat> votes(sources.size());
      std::vector<Status> errors(sources.size());
      // The facing test's normals once per test image, not per source.
      const LookupView to{view.camera,
                          view.world_from_camera,
                          images.image->depth,
                          images.image->color,
                          cv::Mat(),
                          SurfaceNormals(*view.camera, images.image->depth)};
      cv::parallel_for_(
          cv::Range(0, static_cast<int>(sources.size())),
          [&](const cv::Range& range) {
            for (int s = range.start; s < range.end; ++s) {
              const View& from_view =
                  train->views().views[overlap[static_cast<size_t>(s)].frame];
              const TrainingImage& image = *sources[static_cast<size_t>(s)];
              const LookupView from{from_view.camera,
                                    from_view.world_from_camera, image.depth_m,
                                    image.color, image.labels};
              StatusOr<int64_t> n = LookUpLabels(
                  from, to, p.lookup, &votes[static_cast<size_t>(s)]);
              if (!n.ok()) errors[static_cast<size_t>(s)] = n.status();
            }
          });
      for (size_t s = 0; s < errors.size(); ++s) {
        if (!errors[s].ok()) {
          const View& from_view = train->views().views[overlap[s].frame];
          return errors[s].WithContext(
              "from training image " +
              ImageKeyName(from_view.key, train->views().camera_names) +
              " into test image " + ImageKeyName(view.key, test.camera_names));
        }
      }
      sources_used += static_cast<int64_t>(sources.size());
      cv::Mat result;
      labelled +=
          MajorityVote(votes, p.min_votes, images.image->depth.size(), &result);
      RIR_RETURN_IF_ERROR(run.writer.Write(view.key, result));
    }
    ctx.AddCounter("labelled_pixels", static_cast<double>(labelled));
    ctx.AddCounter("sources_per_image",
                   test.views.empty()
                       ? 0.0
                       : static_cast<double>(sources_used) /
                             static_cast<double>(test.views.size()));
    return FinishBaselineRun(ctx, run);
  }
};

}  // namespace

Status RegisterWarpTrainingLabels(NodeRegistry& registry) {
  return registry.Register<WarpTrainingLabels>();
}

}  // namespace rir::baselines
