#include "plugins/recognition/pipeline/localize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/vision/labels/label_lookup.h"
#include "plugins/recognition/pipeline/guided_match.h"

namespace rir::recognition {
namespace {

// Sets the pixels of the test view whose 3D point a keyframe image sees on
// a labelled pixel (unmovable_only: on unmovable structure) within
// agree_depth_m: the lookup of label_lookup.h with an absolute tolerance.
Status MarkAgreement(const TestPlace& place, const KeyframeOverlap& kf,
                     const LookupView& test, double agree_depth_m,
                     bool unmovable_only, cv::Mat* mask) {
  RIR_ASSIGN_OR_RETURN(const LookupView from,
                       place.KeyframeView(kf.frame, kf.camera));
  if (from.labels.empty()) return Status::Ok();
  SourcePixels px;
  RIR_ASSIGN_OR_RETURN(
      int64_t seen,
      LookUpSourcePixels(from, test,
                         DepthTolerance{0.0, agree_depth_m, /*facing=*/false},
                         &px));
  if (seen == 0) return Status::Ok();
  for (int v = 0; v < mask->rows; ++v) {
    const uint8_t* s = px.seen.ptr<uint8_t>(v);
    const int32_t* id = px.labels.ptr<int32_t>(v);
    uint8_t* m = mask->ptr<uint8_t>(v);
    for (int u = 0; u < mask->cols; ++u) {
      if (s[u] && id[u] != 0 && (!unmovable_only || place.IsUnmovable(id[u]))) {
        m[u] = 1;
      }
    }
  }
  return Status::Ok();
}

// A test view sampled at every `step`-th pixel in each direction: sample
// (u, v) is pixel (step u, step v), so the camera keeps its rays with
// fx / step, cx / step (the lookups of label_lookup.h then cost 1 / step^2).
struct SampledView {
  Camera camera;
  cv::Mat depth;
  int step = 1;
};

SampledView Sample(const Camera& cam, const cv::Mat& depth, int step) {
  SampledView out;
  out.step = step;
  out.camera = cam;
  if (step == 1) {
    out.depth = depth;
    return out;
  }
  out.camera.width = (cam.width + step - 1) / step;
  out.camera.height = (cam.height + step - 1) / step;
  out.camera.fx = cam.fx / step;
  out.camera.fy = cam.fy / step;
  out.camera.cx = cam.cx / step;
  out.camera.cy = cam.cy / step;
  out.depth.create(out.camera.height, out.camera.width, CV_32FC1);
  for (int v = 0; v < out.depth.rows; ++v) {
    const float* in = depth.ptr<float>(v * step);
    float* o = out.depth.ptr<float>(v);
    for (int u = 0; u < out.depth.cols; ++u) o[u] = in[u * step];
  }
  return out;
}

// The samples of one test view (at world_from_camera) that agree with the
// `max_keyframes` most overlapping keyframe images (MarkAgreement);
// `overlap` gets those images. `mask` has the sampled view's size.
Status AgreeingPixels(const TestPlace& place, const Camera& full_camera,
                      const SampledView& view, const Rigid3d& world_from_camera,
                      const LocalizeOptions& options, bool unmovable_only,
                      std::vector<KeyframeOverlap>* overlap, cv::Mat* mask) {
  *overlap = place.index.Query(full_camera, world_from_camera, 1,
                               static_cast<size_t>(options.max_keyframes));
  *mask = cv::Mat::zeros(view.depth.size(), CV_8UC1);
  const Camera& cam = view.camera;
  const LookupView test{&cam, world_from_camera, view.depth, cv::Mat(),
                        cv::Mat()};
  for (const KeyframeOverlap& kf : *overlap) {
    RIR_RETURN_IF_ERROR(MarkAgreement(place, kf, test, options.agree_depth_m,
                                      unmovable_only, mask)
                            .WithContext("camera " + cam.name));
  }
  return Status::Ok();
}

// Per camera of the rig at one base pose: the sampled test view, the
// keyframe images it overlaps and the samples that agree with them
// (AgreeingPixels). The view agreement of a refined pose and the next
// pass's areas from that pose are the same lookups, so a pass hands its
// masks on (when the areas use every labelled pixel, as by default).
struct PoseMasks {
  Rigid3d world_from_base;
  bool unmovable_only = false;
  std::vector<SampledView> views;
  std::vector<std::vector<KeyframeOverlap>> overlap;
  std::vector<cv::Mat> mask;
};

StatusOr<PoseMasks> MasksAt(const TestPlace& place,
                            const std::vector<RgbdImage>& images,
                            const Rigid3d& world_from_base,
                            const LocalizeOptions& options,
                            bool unmovable_only) {
  const Rig& rig = place.keyframes.rig;
  PoseMasks out;
  out.world_from_base = world_from_base;
  out.unmovable_only = unmovable_only;
  out.views.resize(rig.cameras.size());
  out.overlap.resize(rig.cameras.size());
  out.mask.resize(rig.cameras.size());
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const Camera& cam = rig.cameras[c];
    const cv::Mat& depth = images[c].depth;
    if (depth.size() != cv::Size(cam.width, cam.height)) {
      return InvalidArgumentError(
          "camera " + cam.name + ": image is " + std::to_string(depth.cols) +
          "x" + std::to_string(depth.rows) + ", rig says " +
          std::to_string(cam.width) + "x" + std::to_string(cam.height));
    }
    out.views[c] = Sample(cam, depth, options.sample_step);
    RIR_RETURN_IF_ERROR(AgreeingPixels(
        place, cam, out.views[c], world_from_base * cam.base_from_camera,
        options, unmovable_only, &out.overlap[c], &out.mask[c]));
  }
  return out;
}

// The share of the rig frame's valid depth pixels whose surface the
// keyframes saw there (masks of every labelled pixel). Under planar motion
// only those above the floor (world z > base height + floor_margin_m)
// count: the floor agrees at any x, y and yaw, in any room.
double ViewAgreement(const TestPlace& place, const PoseMasks& masks,
                     const LocalizeOptions& options) {
  const Rig& rig = place.keyframes.rig;
  int64_t above = 0, agree = 0;
  const double floor_z = options.motion == BaseMotion::kPlanar
                             ? place.base_height_m + options.floor_margin_m
                             : -std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const SampledView& view = masks.views[c];
    const Camera& cam = view.camera;
    const cv::Mat& mask = masks.mask[c];
    const Rigid3d world_from_camera =
        masks.world_from_base * rig.cameras[c].base_from_camera;
    const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
    const Eigen::Vector3d& t = world_from_camera.translation;
    for (int v = 0; v < mask.rows; ++v) {
      const float* d = view.depth.ptr<float>(v);
      const uint8_t* m = mask.ptr<uint8_t>(v);
      for (int u = 0; u < mask.cols; ++u) {
        if (!(d[u] > 0.0f) || !std::isfinite(d[u])) continue;
        const double z =
            r.row(2).dot(Eigen::Vector3d(d[u] * (u - cam.cx) / cam.fx,
                                         d[u] * (v - cam.cy) / cam.fy, d[u])) +
            t.z();
        if (z <= floor_z) continue;
        ++above;
        agree += m[u] != 0;
      }
    }
  }
  return above > 0 ? static_cast<double>(agree) / above : 0.0;
}

// Drops connected areas of `mask` smaller than min_area pixels.
void DropSmallAreas(int min_area, cv::Mat* mask) {
  cv::Mat ids, stats, centroids;
  const int n =
      cv::connectedComponentsWithStats(*mask, ids, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> keep(static_cast<size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    keep[static_cast<size_t>(i)] =
        stats.at<int>(i, cv::CC_STAT_AREA) >= min_area ? 1 : 0;
  }
  for (int v = 0; v < mask->rows; ++v) {
    const int32_t* id = ids.ptr<int32_t>(v);
    uint8_t* m = mask->ptr<uint8_t>(v);
    for (int u = 0; u < mask->cols; ++u)
      m[u] = keep[static_cast<size_t>(id[u])];
  }
}

}  // namespace

StatusOr<std::vector<LiftedFeatures>> ExtractFrameFeatures(
    const Rig& rig, const std::vector<RgbdImage>& images,
    const SiftOptions& sift) {
  if (images.size() != rig.cameras.size()) {
    return InvalidArgumentError(
        "frame has " + std::to_string(images.size()) + " images for a rig of " +
        std::to_string(rig.cameras.size()) + " cameras");
  }
  std::vector<LiftedFeatures> out(images.size());
  std::vector<Status> errors(images.size());
  cv::parallel_for_(
      cv::Range(0, static_cast<int>(images.size())), [&](const cv::Range& r) {
        for (int c = r.start; c < r.end; ++c) {
          const size_t i = static_cast<size_t>(c);
          StatusOr<LiftedFeatures> f = ExtractLiftedSift(
              rig.cameras[i], images[i].color, images[i].depth, sift);
          if (f.ok()) {
            out[i] = std::move(*f);
          } else {
            errors[i] = f.status();
          }
        }
      });
  for (size_t c = 0; c < errors.size(); ++c) {
    if (!errors[c].ok()) {
      return errors[c].WithContext("camera " + rig.cameras[c].name);
    }
  }
  return out;
}

namespace {

// One pass of the header's steps from `predicted`, matching within
// `radius_m`. `at_predicted`: the masks at `predicted` when a previous
// pass computed them (nullptr: computed here); `at_fit` gets those of the
// refined pose when the view agreement was computed (else it is cleared).
StatusOr<LocalizeResult> LocalizeOnce(
    const TestPlace& place, const std::vector<RgbdImage>& images,
    const std::vector<LiftedFeatures>& features, const Rigid3d& predicted,
    const PoseMasks* at_predicted, double radius_m,
    const LocalizeOptions& options, PoseMasks* at_fit) {
  const Rig& rig = place.keyframes.rig;
  at_fit->mask.clear();
  if (images.size() != rig.cameras.size() ||
      features.size() != rig.cameras.size()) {
    return InvalidArgumentError("frame does not fit the place's rig of " +
                                std::to_string(rig.cameras.size()) +
                                " cameras");
  }
  PoseMasks computed;
  if (at_predicted == nullptr ||
      at_predicted->unmovable_only != options.unmovable_only) {
    RIR_ASSIGN_OR_RETURN(computed, MasksAt(place, images, predicted, options,
                                           options.unmovable_only));
    at_predicted = &computed;
  }
  LocalizeResult out;
  out.world_from_base = predicted;
  out.inliers_per_camera.assign(rig.cameras.size(), 0);
  std::vector<Eigen::Vector3d> base_points, world_points;
  std::vector<int> point_camera;
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const Camera& cam = rig.cameras[c];
    const Rigid3d world_from_camera = predicted * cam.base_from_camera;
    const SampledView& view = at_predicted->views[c];
    const std::vector<KeyframeOverlap>& overlap = at_predicted->overlap[c];
    cv::Mat mask = at_predicted->mask[c].clone();
    const double scale = static_cast<double>(cam.width) * cam.height /
                         (640.0 * 480.0 * view.step * view.step);
    // Closed first: invalid depth (holes wider than a pixel, sparse sensors)
    // leaves gaps that would cut an area into pieces under min_area_px.
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    DropSmallAreas(std::max(1, static_cast<int>(options.min_area_px * scale)),
                   &mask);
    const LiftedFeatures& f = features[c];
    std::vector<int> candidates;
    for (size_t i = 0; i < f.keypoints.size(); ++i) {
      const cv::Point p(cvRound(f.keypoints[i].pt.x / view.step),
                        cvRound(f.keypoints[i].pt.y / view.step));
      if (p.x >= 0 && p.y >= 0 && p.x < mask.cols && p.y < mask.rows &&
          mask.at<uint8_t>(p)) {
        candidates.push_back(static_cast<int>(i));
      }
    }
    out.keypoints += static_cast<int>(candidates.size());
    if (candidates.empty()) continue;
    cv::Mat query(static_cast<int>(candidates.size()), f.descriptors.cols,
                  f.descriptors.type());
    std::vector<Eigen::Vector3d> query_world(candidates.size());
    for (size_t k = 0; k < candidates.size(); ++k) {
      f.descriptors.row(candidates[k]).copyTo(query.row(static_cast<int>(k)));
      query_world[k] = world_from_camera *
                       f.points_camera[static_cast<size_t>(candidates[k])];
    }
    GuidedMatchOptions guided;
    guided.radius_m = radius_m;
    guided.max_ratio = options.match.max_ratio;
    guided.cross_check = options.match.cross_check;
    for (const KeyframeOverlap& kf : overlap) {
      const KeyframeFeatures& ref = place.Features(kf.frame, kf.camera);
      if (ref.descriptors.rows == 0) continue;
      const std::vector<cv::DMatch> matches = GuidedMatch(
          query, query_world, ref.descriptors, ref.points_world,
          options.unmovable_only ? ref.unmovable : std::vector<uint8_t>{},
          guided);
      for (const cv::DMatch& m : matches) {
        const Eigen::Vector3d& p_cam = f.points_camera[static_cast<size_t>(
            candidates[static_cast<size_t>(m.queryIdx)])];
        base_points.push_back(cam.base_from_camera * p_cam);
        world_points.push_back(
            ref.points_world[static_cast<size_t>(m.trainIdx)]);
        point_camera.push_back(static_cast<int>(c));
      }
    }
  }
  out.matches = static_cast<int>(base_points.size());
  if (out.matches < options.min_inliers) {
    out.failure = std::to_string(out.matches) +
                  " guided matches < min_inliers " +
                  std::to_string(options.min_inliers);
    return out;
  }
  const BasePoseRansacResult fit =
      EstimateBasePoseRansac(options.motion, base_points, world_points,
                             place.base_height_m, options.ransac);
  out.inliers = fit.num_inliers;
  out.rmse_m = fit.rmse_m;
  out.confidence = out.matches > 0
                       ? static_cast<double>(fit.num_inliers) / out.matches
                       : 0.0;
  for (size_t i = 0; i < fit.inlier_mask.size(); ++i) {
    if (fit.inlier_mask[i])
      ++out.inliers_per_camera[static_cast<size_t>(point_camera[i])];
  }
  if (!fit.success || fit.num_inliers < options.min_inliers) {
    out.failure = std::to_string(fit.num_inliers) + " inliers < min_inliers " +
                  std::to_string(options.min_inliers);
    return out;
  }
  out.correction_m =
      (fit.world_from_base.translation - predicted.translation).norm();
  out.correction_deg = RotationDistanceDeg(fit.world_from_base, predicted);
  if (fit.rmse_m > options.max_rmse_m) {
    out.failure =
        "inlier RMS " + std::to_string(fit.rmse_m) + " m > max_rmse_m";
    return out;
  }
  if (out.correction_m > options.max_correction_m ||
      out.correction_deg > options.max_correction_deg) {
    out.failure = "correction " + std::to_string(out.correction_m) + " m / " +
                  std::to_string(out.correction_deg) +
                  " deg exceeds max_correction";
    return out;
  }
  RIR_ASSIGN_OR_RETURN(*at_fit, MasksAt(place, images, fit.world_from_base,
                                        options, /*unmovable_only=*/false));
  out.agreement = ViewAgreement(place, *at_fit, options);
  if (out.agreement < options.min_agreement) {
    out.failure = "only " + std::to_string(out.agreement) +
                  " of the view above the floor agrees with the place < "
                  "min_agreement";
    return out;
  }
  out.world_from_base = fit.world_from_base;
  out.flagged = false;
  return out;
}

}  // namespace

StatusOr<LocalizeResult> LocalizeFrame(
    const TestPlace& place, const std::vector<RgbdImage>& images,
    const std::vector<LiftedFeatures>& features, const Rigid3d& predicted,
    const LocalizeOptions& options) {
  PoseMasks masks;
  RIR_ASSIGN_OR_RETURN(LocalizeResult out,
                       LocalizeOnce(place, images, features, predicted, nullptr,
                                    options.search_radius_m, options, &masks));
  for (int pass = 1; pass < options.passes && !out.flagged &&
                     (out.correction_m > options.repeat_above_m ||
                      out.correction_deg > options.repeat_above_deg);
       ++pass) {
    // A large correction means the prediction's areas and guided matches
    // were those of a pose that far off: match again from the refined one,
    // whose error is a pass's residual, within refine_radius_m.
    PoseMasks next;
    RIR_ASSIGN_OR_RETURN(
        LocalizeResult again,
        LocalizeOnce(place, images, features, out.world_from_base, &masks,
                     options.refine_radius_m, options, &next));
    if (again.flagged) break;
    masks = std::move(next);
    const double step_m = again.correction_m, step_deg = again.correction_deg;
    again.correction_m =
        (again.world_from_base.translation - predicted.translation).norm();
    again.correction_deg =
        RotationDistanceDeg(again.world_from_base, predicted);
    out = std::move(again);
    if (step_m <= options.repeat_above_m &&
        step_deg <= options.repeat_above_deg) {
      break;
    }
  }
  return out;
}

}  // namespace rir::recognition
