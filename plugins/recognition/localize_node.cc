// recognition/Localize — the refined base pose of every test rig frame
// (paper §5.1, pipeline/localize.h), each frame starting from the previous
// frame's refined pose (spatial continuity).
//
// Inputs:  FEATURED (stream, rir.recognition.FeaturedFrame: the frames with
//          their SIFT, recognition/ExtractFeatures), RIG (side, rir.Rig:
//          the test sequence's rig; it must have the place's cameras and
//          sizes).
// Outputs: LOCALIZED (stream, rir.recognition.LocalizedFrame).
// Params:  place (the place directory); initial_pose: truth (the first
//          frame's ground truth, mapped into the place's world by
//          PlaceFromTruth), given (initial_x_m, initial_y_m,
//          initial_yaw_deg in the place's world) or relocalize (no prior:
//          relocalize.h); perturb_m / perturb_deg added to a truth or given
//          first pose (x and yaw; for tests and robustness runs);
//          relocalize; kidnapped (every frame without a prior, to measure
//          relocalisation alone); motion: planar (the robot's base on the
//          floor, the paper) or rigid (6 DoF: a hand-held or arm-mounted
//          camera; the first pose and the predictions keep all six degrees);
//          the localisation thresholds (localize.h).
// The prediction is the previous pose moved by the last step between two
// trusted frames (constant velocity). A frame the prediction does not
// localise is relocalised without it (with `relocalize`); if that fails
// too, it is flagged and keeps its prediction as its pose, and the next
// frame starts from it without a step. A tracked pose that explains less of
// the view than relocalisation's bound (relocalize_min_agreement) is
// doubtful: it is relocalised too, and the pose that explains more of the
// view is kept.

#include <chrono>
#include <cmath>

#include "engine/runtime/node.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/ports.h"
#include "plugins/recognition/pipeline/planar_pose.h"
#include "plugins/recognition/pipeline/relocalize.h"
#include "plugins/recognition/recognition_nodes.h"

namespace rir::recognition {
namespace {

enum class InitialPose { kTruth, kGiven, kRelocalize };

struct LocalizeNodeOptions {
  std::string place;
  InitialPose initial_pose = InitialPose::kTruth;
  double initial_x_m = 0, initial_y_m = 0, initial_yaw_deg = 0;
  double perturb_m = 0, perturb_deg = 0;
  bool relocalize = true;
  bool kidnapped = false;
  double keyframe_cache_mb = TestPlaceOptions().keyframe_cache_mb;
  LocalizeOptions localize;
  RelocalizeOptions relocalize_options;
};

const ParamBinding<LocalizeNodeOptions>& Params() {
  static const ParamBinding<LocalizeNodeOptions> b = [] {
    using O = LocalizeNodeOptions;
    using L = LocalizeOptions;
    ParamBinding<O> p;
    p.Bind("place", &O::place, "the place directory (place.yaml)")
        .Path()
        .Required();
    p.BindEnum("initial_pose", &O::initial_pose,
               {{"truth", InitialPose::kTruth},
                {"given", InitialPose::kGiven},
                {"relocalize", InitialPose::kRelocalize}},
               "first frame's pose: its ground truth, initial_x_m/y_m/yaw_deg, "
               "or found without a prior");
    p.BindEnum("motion", Field(&O::localize, &L::motion),
               {{"planar", BaseMotion::kPlanar}, {"rigid", BaseMotion::kRigid}},
               "how the rig moves: on the floor (x, y, yaw) or in 6 DoF");
    p.Bind("kidnapped", &O::kidnapped,
           "localise every frame without a prior, by relocalisation alone "
           "(measures relocalisation; the run ignores initial_pose)");
    p.Bind("relocalize", &O::relocalize,
           "relocalise a frame that the prediction does not localise");
    p.Bind("relocalize_min_agreement",
           Field(&O::relocalize_options, &RelocalizeOptions::min_agreement),
           "share of the view a relocalised pose must explain")
        .Range(0.0, 1.0);
    p.Bind("relocalize_candidates",
           Field(&O::relocalize_options, &RelocalizeOptions::candidates),
           "relocalisation: (camera, keyframe image) pairs verified")
        .Range(1, 10000);
    p.Bind("initial_x_m", &O::initial_x_m, "given first pose: x").Units("m");
    p.Bind("initial_y_m", &O::initial_y_m, "given first pose: y").Units("m");
    p.Bind("initial_yaw_deg", &O::initial_yaw_deg, "given first pose: yaw")
        .Units("deg");
    p.Bind("perturb_m", &O::perturb_m, "added to the first pose's x (world)")
        .Range(-5, 5)
        .Units("m");
    p.Bind("perturb_deg", &O::perturb_deg,
           "turns the first pose about the world's z axis")
        .Range(-180, 180)
        .Units("deg");
    p.Bind("keyframe_cache_mb", &O::keyframe_cache_mb,
           "decoded keyframe images kept in memory for the run (the others "
           "are read again when a view needs them); 0: no limit")
        .Range(0.0, 1e7)
        .Units("MiB");
    p.Bind("max_keyframes", Field(&O::localize, &L::max_keyframes),
           "keyframe images matched per test camera")
        .Range(1, 100);
    p.Bind("unmovable_only", Field(&O::localize, &L::unmovable_only),
           "match keypoints on unmovable structure only (else on every "
           "labelled pixel)");
    p.Bind("agree_depth_m", Field(&O::localize, &L::agree_depth_m),
           "depth agreement of the areas matched")
        .Range(0.005, 2.0)
        .Units("m");
    p.Bind("min_area_px", Field(&O::localize, &L::min_area_px),
           "smallest agreeing area, at 640x480")
        .Range(1, 1000000);
    p.Bind("sample_step", Field(&O::localize, &L::sample_step),
           "find the agreeing areas and the view agreement on every n-th "
           "pixel in each direction")
        .Range(1, 8)
        .Units("px");
    p.Bind("search_radius_m", Field(&O::localize, &L::search_radius_m),
           "largest distance of a match from its predicted place")
        .Range(0.01, 10.0)
        .Units("m");
    p.Bind("refine_radius_m", Field(&O::localize, &L::refine_radius_m),
           "the same for the passes after the first, from a refined pose")
        .Range(0.01, 10.0)
        .Units("m");
    p.Bind("min_agreement", Field(&O::localize, &L::min_agreement),
           "share of the view above the floor that must agree with the place")
        .Range(0.0, 1.0);
    p.Bind("min_inliers", Field(&O::localize, &L::min_inliers),
           "inliers a trusted pose needs")
        .Range(3, 100000);
    p.Bind("max_rmse_m", Field(&O::localize, &L::max_rmse_m),
           "inlier RMS a trusted pose may have")
        .Range(0.001, 1.0)
        .Units("m");
    return p;
  }();
  return b;
}

class Localize : public Node {
 public:
  static constexpr StreamIn<FeaturedFrame> kFeatured{
      "FEATURED",
      "test rig frames with their SIFT (recognition/ExtractFeatures)"};
  static constexpr SideIn<Rig> kRig{"RIG", "the rig of the test frames"};
  static constexpr StreamOut<LocalizedFrame> kLocalized{
      "LOCALIZED", "the frames with their refined pose"};

  static NodeContract Contract() {
    NodeContract c("recognition/Localize",
                   "Refined base pose of each test frame against the place's "
                   "keyframes (paper 5.1).");
    c.Input(kFeatured).Input(kRig).Output(kLocalized);
    Params().AddTo(&c.params);
    c.concurrency = Concurrency::kSerial;
    return c;
  }

  Status Open(NodeContext& ctx) override {
    o_ = Params().Apply(ctx.params());
    o_.relocalize_options.refine = o_.localize;  // the same thresholds
    StatusOr<std::shared_ptr<const TestPlace>> place =
        SharedTestPlace(o_.place, o_.keyframe_cache_mb);
    if (!place.ok()) return place.status().WithContext("param place");
    place_ = *place;
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    RIR_RETURN_IF_ERROR(CheckRigMatchesPlace(*rig, *place_, "input RIG"));
    if (o_.initial_pose == InitialPose::kGiven &&
        o_.localize.motion != BaseMotion::kPlanar) {
      return InvalidArgumentError(
          "param initial_pose: given takes x, y and yaw, a planar pose; with "
          "motion: rigid use initial_pose: truth (with perturb_m/perturb_deg) "
          "or relocalize");
    }
    if (o_.initial_pose == InitialPose::kTruth &&
        !place_->place_from_truth.ok()) {
      return place_->place_from_truth.status().WithContext(
          "param initial_pose: truth");
    }
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const FeaturedFrame* featured, ctx.Input(kFeatured));
    const RigFrame* frame = &featured->frame;
    LocalizedFrame out;
    out.frame = featured->frame;
    out.features = featured->features;
    out.features_s = featured->features_s;
    if (out.features.size() != place_->keyframes.rig.cameras.size()) {
      return InvalidArgumentError(
          "tick " + std::to_string(frame->tick) + ": features of " +
          std::to_string(out.features.size()) + " cameras for a rig of " +
          std::to_string(place_->keyframes.rig.cameras.size()));
    }
    auto t1 = std::chrono::steady_clock::now();
    if (o_.kidnapped) previous_.reset(), step_.reset();
    if (!previous_ && o_.initial_pose != InitialPose::kRelocalize &&
        !o_.kidnapped) {
      RIR_ASSIGN_OR_RETURN(Rigid3d first, FirstPose(*frame));
      const Eigen::Quaterniond turn(Eigen::AngleAxisd(
          o_.perturb_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
      previous_ = Allowed(
          Rigid3d(turn * first.rotation,
                  first.translation + Eigen::Vector3d(o_.perturb_m, 0.0, 0.0)));
    }
    if (previous_) {
      // Constant velocity: the last trusted step again (the rig moves
      // smoothly between frames; without two trusted frames, no step).
      out.predicted = step_ ? Allowed(*previous_ * *step_) : *previous_;
      RIR_ASSIGN_OR_RETURN(
          out.localization,
          LocalizeFrame(*place_, out.frame.images, out.features, out.predicted,
                        o_.localize));
    } else {
      out.localization.failure = "no prior pose";
    }
    if (out.localization.flagged && (o_.relocalize || !previous_)) {
      RIR_ASSIGN_OR_RETURN(
          RelocalizeResult r,
          RelocalizeFrame(*place_, out.frame.images, out.features,
                          o_.relocalize_options));
      ctx.AddCounter("relocalization_attempts", 1);
      if (!r.localization.flagged) {
        r.localization.relocalized = true;
        out.localization = std::move(r.localization);
      } else if (!previous_) {
        out.localization.failure = "relocalisation: " + r.localization.failure;
      }
    }
    if (!out.localization.flagged && !out.localization.relocalized &&
        o_.relocalize &&
        out.localization.agreement < o_.relocalize_options.min_agreement) {
      // A tracked pose that explains less of the view than a relocalised
      // one must is doubtful: a prediction far off (a turn between sparse
      // frames) can lead guided matching to a consistent wrong fit on
      // repeated structure, which still half agrees. Relocalisation is the
      // second opinion; the pose that explains more of the view is kept.
      RIR_ASSIGN_OR_RETURN(
          RelocalizeResult r,
          RelocalizeFrame(*place_, out.frame.images, out.features,
                          o_.relocalize_options));
      ctx.AddCounter("doubtful_frames", 1);
      if (!r.localization.flagged &&
          r.localization.agreement > out.localization.agreement) {
        r.localization.relocalized = true;
        out.localization = std::move(r.localization);
        ctx.AddCounter("doubtful_frames_relocalized", 1);
      }
    }
    if (!previous_) {
      out.predicted = out.localization.world_from_base;  // nothing predicted
    }
    auto t2 = std::chrono::steady_clock::now();
    out.localize_s = std::chrono::duration<double>(t2 - t1).count();
    // The step needs two trusted poses; a relocalised one counts (it passed
    // the stricter agreement bound), so a turn continues after it.
    if (!out.localization.flagged && previous_trusted_) {
      step_ = previous_->Inverse() * out.localization.world_from_base;
    } else {
      step_.reset();
    }
    previous_trusted_ = !out.localization.flagged;
    // A flagged first frame without a prior has no pose to start from: the
    // next frame relocalises again.
    if (!out.localization.flagged || previous_) {
      previous_ = out.localization.world_from_base;
    }
    ctx.AddCounter("frames", 1);
    ctx.AddCounter("flagged", out.localization.flagged ? 1 : 0);
    ctx.AddCounter("inliers", out.localization.inliers);
    ctx.AddCounter("relocalized", out.localization.relocalized ? 1 : 0);
    CountKeyframeReads(ctx);
    return ctx.Emit(kLocalized, std::move(out));
  }

 private:
  StatusOr<Rigid3d> FirstPose(const RigFrame& frame) const {
    if (o_.initial_pose == InitialPose::kGiven) {
      return PlanarPose(o_.initial_x_m, o_.initial_y_m,
                        o_.initial_yaw_deg * M_PI / 180.0,
                        place_->base_height_m);
    }
    // Camera 0's true pose into the place's world, then the base by the
    // place's calibrated rig (gauge-free: SfM fixes camera 0's mounting).
    std::optional<Rigid3d> cam0;
    if (!frame.world_from_camera.empty() && frame.world_from_camera[0]) {
      cam0 = frame.world_from_camera[0];
    }
    if (!cam0) {
      return FailedPreconditionError(
          "param initial_pose: truth, but tick " + std::to_string(frame.tick) +
          " has no ground-truth pose (give initial_pose: given and "
          "initial_x_m/initial_y_m/initial_yaw_deg)");
    }
    const Rigid3d base =
        *place_->place_from_truth * *cam0 *
        place_->keyframes.rig.cameras[0].base_from_camera.Inverse();
    return Allowed(base);
  }

  // The keyframe cache's figures since the last frame (counters add up:
  // the peak's increments sum to the peak). Covers every stage's reads.
  void CountKeyframeReads(NodeContext& ctx) {
    if (!place_->keyframes.cache) return;
    const KeyframeCacheStats now = place_->keyframes.cache->stats();
    ctx.AddCounter("keyframe_requests", now.requests - cache_seen_.requests);
    ctx.AddCounter("keyframe_reads", now.reads - cache_seen_.reads);
    const auto mb = [](size_t bytes) {
      return static_cast<int64_t>(bytes / (1024 * 1024));
    };
    ctx.AddCounter("keyframe_cache_peak_mb",
                   mb(now.peak_bytes) - mb(cache_seen_.peak_bytes));
    cache_seen_ = now;
  }

  Rigid3d Allowed(const Rigid3d& pose) const {
    return AllowedPart(o_.localize.motion, pose, place_->base_height_m);
  }

  LocalizeNodeOptions o_;
  std::shared_ptr<const TestPlace> place_;
  std::optional<Rigid3d> previous_;
  std::optional<Rigid3d> step_;  // previous_from_current of the last step
  bool previous_trusted_ = false;
  KeyframeCacheStats cache_seen_;
};

}  // namespace

Status RegisterLocalize(NodeRegistry& registry) {
  return registry.Register<Localize>();
}

}  // namespace rir::recognition
