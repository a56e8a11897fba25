#include "plugins/recognition/pipeline/relocalize.h"

#include <algorithm>

#include "plugins/recognition/pipeline/planar_pose.h"

namespace rir::recognition {
namespace {

struct Candidate {
  double score = 0;
  int camera = 0;  // test camera
  int image = 0;   // index into TestPlace::features
};

struct Hypothesis {
  int inliers = 0;
  Rigid3d world_from_base;
};

}  // namespace

StatusOr<RelocalizeResult> RelocalizeFrame(
    const TestPlace& place, const std::vector<RgbdImage>& images,
    const std::vector<LiftedFeatures>& features,
    const RelocalizeOptions& options) {
  const Rig& rig = place.keyframes.rig;
  if (features.size() != rig.cameras.size()) {
    return InvalidArgumentError("frame does not fit the place's rig");
  }
  RelocalizeResult out;
  out.localization.failure = "no keyframe verified";
  std::vector<Candidate> candidates;
  for (size_t c = 0; c < features.size(); ++c) {
    if (features[c].descriptors.rows == 0) continue;
    const BowVector bow = place.vocabulary.Transform(features[c].descriptors);
    for (size_t k = 0; k < place.keyframe_bow.size(); ++k) {
      if (place.keyframe_bow[k].empty()) continue;
      candidates.push_back({BowScore(bow, place.keyframe_bow[k]),
                            static_cast<int>(c), static_cast<int>(k)});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) {
              return a.score != b.score ? a.score > b.score : a.image < b.image;
            });
  if (static_cast<int>(candidates.size()) > options.candidates) {
    candidates.resize(static_cast<size_t>(options.candidates));
  }
  std::vector<Hypothesis> hypotheses;
  for (const Candidate& cand : candidates) {
    const LiftedFeatures& f = features[static_cast<size_t>(cand.camera)];
    const KeyframeFeatures& ref =
        place.features[static_cast<size_t>(cand.image)];
    RIR_ASSIGN_OR_RETURN(
        std::vector<cv::DMatch> matches,
        MatchDescriptors(f.descriptors, ref.descriptors, options.match));
    if (static_cast<int>(matches.size()) < options.min_inliers) continue;
    const Camera& cam = rig.cameras[static_cast<size_t>(cand.camera)];
    std::vector<Eigen::Vector3d> base_points, world_points;
    for (const cv::DMatch& m : matches) {
      base_points.push_back(cam.base_from_camera *
                            f.points_camera[static_cast<size_t>(m.queryIdx)]);
      world_points.push_back(ref.points_world[static_cast<size_t>(m.trainIdx)]);
    }
    const BasePoseRansacResult fit =
        EstimateBasePoseRansac(options.refine.motion, base_points, world_points,
                               place.base_height_m, options.ransac);
    if (!fit.success || fit.num_inliers < options.min_inliers) continue;
    hypotheses.push_back({fit.num_inliers, fit.world_from_base});
  }
  out.hypotheses = static_cast<int>(hypotheses.size());
  std::stable_sort(hypotheses.begin(), hypotheses.end(),
                   [](const Hypothesis& a, const Hypothesis& b) {
                     return a.inliers > b.inliers;
                   });
  LocalizeOptions refine = options.refine;
  refine.min_agreement = options.min_agreement;
  for (const Hypothesis& h : hypotheses) {
    RIR_ASSIGN_OR_RETURN(
        LocalizeResult refined,
        LocalizeFrame(place, images, features, h.world_from_base, refine));
    if (!refined.flagged) {
      out.localization = std::move(refined);
      return out;
    }
    out.localization.failure = "refinement: " + refined.failure;
  }
  return out;
}

}  // namespace rir::recognition
