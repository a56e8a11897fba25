// rir_sfm_sweep DATASET VARIANT... — runs RunPanoramicSfm on one dataset
// (keypoints extracted once) for each VARIANT and prints one line per
// variant: ATE RMSE against the dataset's ground truth, frames placed,
// pairs accepted and the SfM time. This is how the README's algorithm
// choices were measured.
//
// A VARIANT is a comma-separated list of key=value options (or "default"):
//   planar, anisotropic, pixel_sigma_px, loss (huber|cauchy|none),
//   loss_scale_m, inlier_threshold_m, min_inliers, max_back_frames,
//   neighbour_candidates, loop_closure, loop_candidates_per_image,
//   max_matches_per_pair, max_pair_median_error_m, refine,
//   anisotropic_refine, lateral_sigma_rad, segment_frames.
// Keypoint options (max_features, contrast_threshold) come from the
// environment: RIR_SWEEP_MAX_FEATURES, RIR_SWEEP_CONTRAST,
// RIR_SWEEP_DEPTH_SPREAD (max_relative_depth_spread), RIR_SWEEP_BILINEAR
// (bilinear_depth, 0 or 1), RIR_SWEEP_DEPTH_SCALE (every depth times it);
// RIR_SWEEP_DIAG=1 prints where each variant's error comes from. Each
// variant's line also gives the global BA's RMS residual, a figure that
// needs no ground truth.
//
//   rir_sfm_sweep ../shared/data/real/7scenes-redkitchen-a planar=0 \
//       planar=0,anisotropic=0 planar=0,loss=cauchy,loss_scale_m=0.005
//
// rir_sfm_sweep --lens DATASET... checks instead, without ground truth, the
// lens model each dataset is read with (every 2nd frame, as served by the
// reader, i.e. after its undistortion and depth registration): the edge
// chamfer of depth to colour in the centre and the periphery
// (edge_registration.h) and the plumb-line residual radial distortion of
// the served colour images (plumb_line.h: best k1 near 0 = straight edges
// stay straight).

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "engine/vision/io/dataset.h"
#include "engine/vision/calibration/edge_registration.h"
#include "engine/vision/calibration/plumb_line.h"
#include "engine/vision/metrics/trajectory_metrics.h"
#include "plugins/sfm/pipeline/keypoints.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"

namespace {

using rir::sfm::SfmOptions;

// Applies one key=value; false (with a message) for an unknown key.
bool Apply(const std::string& key, const std::string& value, SfmOptions* o) {
  const double v = std::atof(value.c_str());
  const int i = std::atoi(value.c_str());
  if (key == "planar")
    o->planar = i != 0;
  else if (key == "anisotropic")
    o->anisotropic_noise = i != 0;
  else if (key == "pixel_sigma_px")
    o->pixel_sigma_px = v;
  else if (key == "loss")
    o->bundle.loss = value;
  else if (key == "loss_scale_m")
    o->bundle.loss_scale_m = v;
  else if (key == "inlier_threshold_m")
    o->pairwise.ransac.max_error = v;
  else if (key == "min_inliers")
    o->pairwise.min_inliers = i;
  else if (key == "max_back_frames")
    o->max_back_frames = i;
  else if (key == "neighbour_candidates")
    o->neighbour_candidates = i;
  else if (key == "loop_closure")
    o->loop_closure = i != 0;
  else if (key == "loop_candidates_per_image")
    o->loop_candidates_per_image = i;
  else if (key == "max_matches_per_pair")
    o->max_matches_per_pair = i;
  else if (key == "max_pair_median_error_m")
    o->max_pair_median_error_m = v;
  else if (key == "refine")
    o->pairwise.refine = i != 0;
  else if (key == "anisotropic_refine")
    o->pairwise.anisotropic_refine = i != 0;
  else if (key == "lateral_sigma_rad")
    o->pairwise.lateral_sigma_rad = v;
  else if (key == "segment_frames")
    o->segment_frames = i;
  else {
    std::cerr << "rir_sfm_sweep: unknown option '" << key << "'\n";
    return false;
  }
  return true;
}

// RIR_SWEEP_DIAG=1: where the error of a variant comes from, against the
// ground truth (world_from_camera per frame, one-camera datasets):
//  - the trajectory's best similarity alignment: a scale away from 1 is a
//    metric error (depth scale, focal length) that SE(3) ATE mixes in;
//  - per kind of accepted pair (consecutive, sequential further back, loop)
//    the RMS translation / rotation error of its a_from_b and its baseline;
//  - the matches' residuals under the true relative pose, in camera a:
//    mean along the ray (a depth bias) and RMS across it, by depth, and the
//    single depth scale that would fit them best.
void Diagnose(const std::vector<rir::sfm::FrameKeypoints>& frames,
              const std::vector<std::optional<rir::Rigid3d>>& truth,
              const rir::sfm::SfmOptions& options,
              const rir::sfm::SfmResult& result) {
  std::vector<Eigen::Vector3d> est, gt;
  for (size_t n = 0; n < frames.size(); ++n) {
    if (result.world_from_base[n] && truth[n]) {
      est.push_back(result.world_from_base[n]->translation);
      gt.push_back(truth[n]->translation);
    }
  }
  if (est.size() >= 3) {
    Eigen::Matrix3Xd e(3, est.size()), g(3, gt.size());
    for (size_t i = 0; i < est.size(); ++i) e.col(i) = est[i], g.col(i) = gt[i];
    const Eigen::Matrix4d sim = Eigen::umeyama(e, g, true);
    const double scale = sim.block<3, 1>(0, 0).norm();
    const Eigen::Matrix3Xd aligned =
        (sim.block<3, 3>(0, 0) * e).colwise() + sim.block<3, 1>(0, 3);
    std::cout << "  sim3: scale " << scale << ", ATE "
              << std::sqrt((aligned - g).colwise().squaredNorm().mean()) * 100
              << " cm\n";
  }
  // Against the true positions interpolated `shift` frames later: a
  // colour/depth time offset (unsynchronised sensors) shows as a minimum
  // away from 0.
  std::cout << "  ATE against the truth shifted by frames:";
  for (double shift : {-0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75}) {
    rir::Trajectory shifted_truth, estimate;
    for (size_t n = 0; n + 1 < frames.size(); ++n) {
      const size_t m = shift < 0 ? n - 1 : n + 1;
      if (n == 0 && shift < 0) continue;
      if (!truth[n] || !truth[m] || !result.world_from_base[n]) continue;
      rir::Rigid3d pose = *truth[n];
      pose.translation +=
          std::abs(shift) * (truth[m]->translation - truth[n]->translation);
      shifted_truth.entries.push_back({frames[n].timestamp_s, pose});
      estimate.entries.push_back(
          {frames[n].timestamp_s, *result.world_from_base[n]});
    }
    auto ate = rir::ComputeAte(shifted_truth, estimate);
    std::cout << " " << shift << ": " << (ate.ok() ? ate->rmse_m * 100 : -1);
  }
  std::cout << " cm\n";
  const bool verbose = std::getenv("RIR_SWEEP_DIAG_PAIRS") != nullptr;
  struct Stat {
    int n = 0;
    double t2 = 0, r2 = 0, base = 0;
    double t_dot = 0, t_sq = 0, r_dot = 0, r_sq = 0;
  };
  std::map<std::string, Stat> kinds;
  // Residuals under the true pose, binned by depth of point a (0.5 m bins).
  std::map<int, Stat> by_depth;  // t2: across^2 sum, r2: along sum, base: n
  double scale_num = 0, scale_den = 0;
  for (const auto& p : result.pairs) {
    if (!p.accepted || !truth[p.frame_a] || !truth[p.frame_b]) continue;
    const rir::Rigid3d true_a_from_b =
        truth[p.frame_a]->Inverse() * *truth[p.frame_b];
    const std::string kind = p.loop                       ? "loop"
                             : p.frame_b - p.frame_a == 1 ? "next"
                                                          : "back>1";
    Stat& s = kinds[kind];
    const double dt =
        (p.a_from_b.translation - true_a_from_b.translation).norm();
    s.n++;
    s.t2 += dt * dt;
    const double dr = rir::RotationDistanceDeg(p.a_from_b, true_a_from_b);
    s.r2 += dr * dr;
    s.base += true_a_from_b.translation.norm();
    if (verbose) {
      const rir::Rigid3d result_a_from_b =
          result.world_from_base[p.frame_a]->Inverse() *
          *result.world_from_base[p.frame_b];
      std::cout
          << "    " << kind << " " << p.frame_a << "-" << p.frame_b
          << " inliers " << p.inliers << " rmse " << p.rmse_m * 1000
          << " mm baseline " << true_a_from_b.translation.norm() * 100
          << " cm, rot "
          << rir::RotationDistanceDeg(true_a_from_b, rir::Rigid3d())
          << " deg: pair error " << dt * 1000 << " mm, result error "
          << (result_a_from_b.translation - true_a_from_b.translation).norm() *
                 1000
          << " mm\n";
    }
    // Scale of the estimated motion against the true one: translation, and
    // the rotation vector projected on the true one.
    s.t_dot += p.a_from_b.translation.dot(true_a_from_b.translation);
    s.t_sq += true_a_from_b.translation.squaredNorm();
    const Eigen::AngleAxisd ae(p.a_from_b.rotation), at(true_a_from_b.rotation);
    s.r_dot += (ae.axis() * ae.angle()).dot(at.axis() * at.angle());
    s.r_sq += at.angle() * at.angle();
    auto aligned =
        rir::AlignPair(frames[p.frame_a].images[0], frames[p.frame_b].images[0],
                       options.pairwise);
    if (!aligned.ok() || !aligned->success) continue;
    const auto& fa = frames[p.frame_a].images[0].points_camera;
    const auto& fb = frames[p.frame_b].images[0].points_camera;
    for (const auto& [ia, ib] : aligned->inliers) {
      const Eigen::Vector3d moved = true_a_from_b * fb[ib];
      const Eigen::Vector3d r = fa[ia] - moved;
      const Eigen::Vector3d ray = fa[ia].normalized();
      Stat& b = by_depth[static_cast<int>(fa[ia].z() / 0.5)];
      b.n++;
      b.r2 += r.dot(ray);
      b.t2 += (r - r.dot(ray) * ray).squaredNorm();
      const Eigen::Vector3d re = fa[ia] - aligned->a_from_b * fb[ib];
      b.r_sq += (re - re.dot(ray) * ray).squaredNorm();
      // Points s times too far: s * (p_a - R p_b) = t, i.e. d = t / s
      // with the noise in d only (t is exact): u = 1 / s by least squares.
      const Eigen::Vector3d d = fa[ia] - true_a_from_b.rotation * fb[ib];
      scale_num += true_a_from_b.translation.squaredNorm();
      scale_den += true_a_from_b.translation.dot(d);
    }
  }
  for (const auto& [kind, s] : kinds) {
    std::cout << "  " << kind << ": " << s.n << " pairs, RMS error "
              << std::sqrt(s.t2 / s.n) * 1000 << " mm / "
              << std::sqrt(s.r2 / s.n) << " deg, mean baseline "
              << s.base / s.n * 100 << " cm, motion scale translation "
              << s.t_dot / s.t_sq << " rotation " << s.r_dot / s.r_sq << "\n";
  }
  for (const auto& [bin, b] : by_depth) {
    std::cout << "  depth " << bin * 0.5 << "-" << bin * 0.5 + 0.5
              << " m: " << b.n << " matches, mean along ray "
              << b.r2 / b.n * 1000 << " mm, RMS across "
              << std::sqrt(b.t2 / b.n) * 1000 << " mm (estimated pose "
              << std::sqrt(b.r_sq / b.n) * 1000 << " mm)\n";
  }
  if (scale_den > 0) {
    std::cout << "  best depth scale under the true poses "
              << scale_num / scale_den << "\n";
  }
}

// --lens: one line per dataset; false on a read error (printed).
bool CheckLens(const std::string& path) {
  auto reader = rir::OpenDataset(path, {});
  if (!reader.ok()) {
    std::cerr << "rir_sfm_sweep: " << reader.status() << "\n";
    return false;
  }
  const rir::Camera& camera = (*reader)->rig().cameras[0];
  rir::EdgeRegistration edges;
  std::vector<cv::Mat> gray;
  for (int64_t n = 0; n < (*reader)->num_frames(); n += 2) {
    auto frame = (*reader)->ReadFrame(n);
    if (!frame.ok()) {
      std::cerr << "rir_sfm_sweep: " << frame.status() << "\n";
      return false;
    }
    const rir::RgbdImage& image = frame->images[0];
    auto e = rir::MeasureEdgeRegistration(camera, image);
    if (!e.ok()) {
      std::cerr << "rir_sfm_sweep: " << path << ": " << e.status() << "\n";
      return false;
    }
    edges.Add(*e);
    gray.emplace_back();
    cv::cvtColor(image.color, gray.back(), cv::COLOR_BGR2GRAY);
  }
  std::vector<double> k1;
  for (int i = -6; i <= 4; ++i) k1.push_back(0.05 * i);
  auto plumb = rir::ScanPlumbLine(gray, camera, k1);
  std::cout << path << ":\n  edge chamfer centre " << edges.centre.mean_px()
            << " px (radial " << edges.centre.mean_radial_px() << ", matched "
            << edges.centre.matched_fraction() << "), periphery "
            << edges.periphery.mean_px() << " px (radial "
            << edges.periphery.mean_radial_px() << ", matched "
            << edges.periphery.matched_fraction() << "), " << edges.images
            << " images\n";
  if (!plumb.ok()) {
    std::cout << "  plumb line: " << plumb.status() << "\n";
    return true;
  }
  std::cout << "  plumb line: residual k1 " << plumb->best_k1 << " over "
            << plumb->pieces << " straight pieces; mean RMS px by k1:";
  for (size_t i = 0; i < k1.size(); ++i) {
    std::cout << " " << k1[i] << ":" << plumb->mean_rms_px[i];
  }
  std::cout << "\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::string(argv[1]) == "--lens") {
    bool ok = true;
    for (int a = 2; a < argc; ++a) ok &= CheckLens(argv[a]);
    return ok ? 0 : 1;
  }
  if (argc < 3) {
    std::cerr << "usage: rir_sfm_sweep DATASET VARIANT...\n"
                 "       rir_sfm_sweep --lens DATASET...\n";
    return 2;
  }
  auto reader = rir::OpenDataset(argv[1], {});
  if (!reader.ok()) {
    std::cerr << "rir_sfm_sweep: " << reader.status() << "\n";
    return 1;
  }
  rir::SiftOptions sift;
  if (const char* m = std::getenv("RIR_SWEEP_MAX_FEATURES")) {
    sift.max_features = std::atoi(m);
  }
  if (const char* c = std::getenv("RIR_SWEEP_CONTRAST")) {
    sift.contrast_threshold = std::atof(c);
  }
  if (const char* d = std::getenv("RIR_SWEEP_DEPTH_SPREAD")) {
    sift.max_relative_depth_spread = std::atof(d);
  }
  if (const char* b = std::getenv("RIR_SWEEP_BILINEAR")) {
    sift.bilinear_depth = std::atoi(b) != 0;
  }
  // RIR_SWEEP_DEPTH_SCALE: every depth multiplied by it (a depth-scale
  // calibration error of the sensor, or its correction).
  const double depth_scale =
      std::getenv("RIR_SWEEP_DEPTH_SCALE")
          ? std::atof(std::getenv("RIR_SWEEP_DEPTH_SCALE"))
          : 1.0;
  // RIR_SWEEP_LATERAL_SCALE: x and y of every lifted point multiplied by it
  // (the focal lengths divided by it).
  const double lateral_scale =
      std::getenv("RIR_SWEEP_LATERAL_SCALE")
          ? std::atof(std::getenv("RIR_SWEEP_LATERAL_SCALE"))
          : 1.0;
  // RIR_SWEEP_K1: first-order radial undistortion of every lifted point
  // (normalised image radius r: x, y divided by 1 + k1 r^2).
  const double radial_k1 = std::getenv("RIR_SWEEP_K1")
                               ? std::atof(std::getenv("RIR_SWEEP_K1"))
                               : 0.0;
  const rir::Rig rig = (*reader)->rig();
  std::vector<rir::sfm::FrameKeypoints> frames;
  rir::Trajectory truth;
  std::vector<std::optional<rir::Rigid3d>> truth_per_frame;
  const bool diagnose = std::getenv("RIR_SWEEP_DIAG") != nullptr &&
                        std::string(std::getenv("RIR_SWEEP_DIAG")) == "1";
  for (int64_t n = 0; n < (*reader)->num_frames(); ++n) {
    auto frame = (*reader)->ReadFrame(n);
    if (!frame.ok()) {
      std::cerr << "rir_sfm_sweep: " << frame.status() << "\n";
      return 1;
    }
    if (frame->world_from_base) {
      truth.entries.push_back({frame->timestamp_s, *frame->world_from_base});
    }
    truth_per_frame.push_back(frame->world_from_base);
    if (depth_scale != 1.0) {
      for (rir::RgbdImage& image : frame->images) image.depth *= depth_scale;
    }
    auto k = rir::sfm::ExtractFrameKeypoints(rig, *frame, sift);
    if (!k.ok()) {
      std::cerr << "rir_sfm_sweep: " << k.status() << "\n";
      return 1;
    }
    // Descriptors as CV_32F whatever SIFT gives (the vocabulary's k-means
    // needs float rows; matching gives the same distances either way).
    for (rir::LiftedFeatures& f : k->images) {
      f.descriptors.convertTo(f.descriptors, CV_32F);
      for (Eigen::Vector3d& p : f.points_camera) {
        const double r2 = p.head<2>().squaredNorm() / (p.z() * p.z());
        p.head<2>() *= lateral_scale / (1.0 + radial_k1 * r2);
      }
    }
    frames.push_back(std::move(*k));
  }
  for (int a = 2; a < argc; ++a) {
    SfmOptions options;
    std::stringstream items(argv[a]);
    std::string item;
    while (std::getline(items, item, ',')) {
      if (item == "default") continue;
      const size_t eq = item.find('=');
      if (eq == std::string::npos ||
          !Apply(item.substr(0, eq), item.substr(eq + 1), &options)) {
        std::cerr << "rir_sfm_sweep: bad variant item '" << item << "'\n";
        return 2;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto result = rir::sfm::RunPanoramicSfm(rig, frames, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    if (!result.ok()) {
      std::cout << argv[a] << ": " << result.status() << "\n";
      continue;
    }
    rir::Trajectory estimate;
    for (size_t n = 0; n < frames.size(); ++n) {
      if (result->world_from_base[n]) {
        estimate.entries.push_back(
            {frames[n].timestamp_s, *result->world_from_base[n]});
      }
    }
    auto ate = rir::ComputeAte(truth, estimate);
    int accepted = 0;
    for (const auto& p : result->pairs) accepted += p.accepted;
    std::cout << argv[a] << ": ATE " << (ate.ok() ? ate->rmse_m * 100 : -1.0)
              << " cm, placed " << estimate.entries.size() << "/"
              << frames.size() << ", pairs " << accepted << "/"
              << result->pairs.size() << ", BA RMS "
              << result->global_summary.final_rmse_m * 1000 << " mm, "
              << seconds << " s\n";
    if (diagnose) Diagnose(frames, truth_per_frame, options, *result);
  }
  return 0;
}
