// baselines/NearestPoseLabels — the paper's "NN pose" baseline (Table 2):
// each test image takes, unchanged, the label map of the training image
// whose view overlaps its own the most, from the test image's pose.
//
// Inputs:  SEQUENCE, RIG, TRAJECTORY? the test frames (frame_views.h;
//          unconnected TRAJECTORY: their ground-truth poses, the strongest
//          version of the baseline)
//          TRAIN_SEQUENCE, TRAIN_RIG, TRAIN_TRAJECTORY?, TRAIN_LABELS?,
//          TRAIN_INSTANCES? the training images and their labels
//          (training_set.h)
// Outputs: ARTIFACTS (side) rir.Artifacts: OUTPUT/labels (one map per test
//          image) and OUTPUT/instances.yaml (the training instance table),
//          for evaluation/LabelMetrics' PREDICTED_FILES
// Params:  output_dir; voxel_size_m, pixel_stride (the overlap index,
//          keyframe_index.h); cache_images.
// Overlap is what KeyframeIndex measures: coarse voxels seen by the
// training image that lie in the test camera's frustum and depth range.
// Depth of the test image is not used (the pose alone picks the image, as
// the paper defines the baseline). A test image that overlaps no training
// image gets an empty map (counter images_without_overlap). OUTPUT/
// nearest.tsv lists per test image the training image copied and the
// shared voxels.

#include <sstream>

#include "engine/runtime/param_binding.h"
#include "engine/runtime/report.h"
#include "plugins/baselines/baselines_nodes.h"
#include "plugins/baselines/training_set.h"

namespace rir::baselines {
namespace {

struct NearestPoseOptions {
  TrainingSetOptions train;
  std::string output_dir;
};

const ParamBinding<NearestPoseOptions>& NearestPoseParams() {
  static const ParamBinding<NearestPoseOptions> b = [] {
    using O = NearestPoseOptions;
    ParamBinding<O> p;
    BindTrainingParams(p, &O::train);
    p.Bind("output_dir", &O::output_dir,
           "folder of labels/<camera>/NNNNNN.png, instances.yaml, "
           "nearest.tsv")
        .OutputFolder();
    return p;
  }();
  return b;
}

class NearestPoseLabels : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("baselines/NearestPoseLabels",
                   "NN pose: the label map of the most overlapping training "
                   "image, copied.");
    AddBaselinePorts(c);
    NearestPoseParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const NearestPoseOptions p = NearestPoseParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(BaselineRun run,
                         OpenBaselineRun(ctx, p.train, p.output_dir,
                                         "baselines/NearestPoseLabels"));
    const FrameViews& test = run.test;
    TrainingSet* train = run.train.get();
    std::ostringstream table;
    table << "# test_image\ttraining_image\tshared_voxels\n";
    int64_t without = 0;
    for (const View& view : test.views) {
      const std::vector<KeyframeOverlap> overlap =
          train->Overlapping(*view.camera, view.world_from_camera, 1);
      const std::string name = ImageKeyName(view.key, test.camera_names);
      if (overlap.empty()) {
        ++without;
        cv::Mat none(view.camera->height, view.camera->width, CV_32SC1,
                     cv::Scalar(0));
        RIR_RETURN_IF_ERROR(run.writer.Write(view.key, none));
        table << name << "\t-\t0\n";
        continue;
      }
      const View& best = train->views().views[overlap[0].frame];
      RIR_ASSIGN_OR_RETURN(std::shared_ptr<const TrainingImage> image,
                           train->Get(overlap[0].frame));
      if (image->labels.size() !=
          cv::Size(view.camera->width, view.camera->height)) {
        return InvalidArgumentError(
            "TRAIN_SEQUENCE image " +
            ImageKeyName(best.key, train->views().camera_names) +
            " is not of the size of test image " + name +
            ": NN pose copies label maps as they are");
      }
      RIR_RETURN_IF_ERROR(run.writer.Write(view.key, image->labels));
      table << name << "\t"
            << ImageKeyName(best.key, train->views().camera_names) << "\t"
            << overlap[0].shared_voxels << "\n";
    }
    RIR_RETURN_IF_ERROR(
        WriteFileAtomically(p.output_dir + "/nearest.tsv", table.str()));
    ctx.AddCounter("images_without_overlap", static_cast<double>(without));
    return FinishBaselineRun(ctx, run);
  }
};

}  // namespace

Status RegisterNearestPoseLabels(NodeRegistry& registry) {
  return registry.Register<NearestPoseLabels>();
}

}  // namespace rir::baselines
