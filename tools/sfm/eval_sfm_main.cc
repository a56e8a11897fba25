// rir_eval_sfm [--pairs] DATASET RESULT_DIR — evaluates an SfM result against
// the dataset's ground truth (DATASET: any dataset the vision layer reads,
// or the image-less truth folder sim/WriteGroundTruth writes): ATE RMSE and
// RPE (TUM definitions, engine/vision/metrics/trajectory_metrics.h) of
// RESULT_DIR/trajectory.txt and, when the dataset has a true rig
// (simulator), the error of RESULT_DIR/rig.yaml per camera (rotation in
// degrees, translation in millimetres), next to the error of the nominal rig
// it started from. Prints JSON; exit 1 on error.
//
// The rig's position and heading on the base are not observable from
// images (bundle_adjustment.h), so extrinsics are compared after expressing
// every camera relative to the reference camera 0. For the same reason the
// base trajectory carries the reference camera's nominal mounting error
// (the sim's true rig is the nominal one perturbed by ~1 cm / 1 deg): a
// 1 cm offset of camera 0 on the base moves every estimated base position by
// 1 cm in a direction that turns with the robot, which no rigid alignment
// removes. So the camera-0 trajectory (world_from_base * base_from_cam0,
// truth with the true rig) is reported too: `ate_camera0_rmse_m`, the
// gauge-free accuracy of the reconstruction. When the base ATE is
// undetermined (base positions on one line, e.g. the first stops of a
// training scan) but the camera-0 one is not, `ate_error` says why and the
// rest is reported.
//
// --pairs adds `pairs`: every pair the run aligned (report.json
// aligned_pairs) against the truth, false ones (> 5 cm or > 2 deg) counted
// by kind and the worst kept ones listed (eval_pairs.h).

#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/metrics/trajectory_metrics.h"
#include "tools/sfm/eval_pairs.h"

namespace {

int Fail(const rir::Status& s) {
  std::cerr << "rir_eval_sfm: " << s << "\n";
  return 1;
}

nlohmann::json RigErrors(const rir::Rig& estimate, const rir::Rig& truth) {
  nlohmann::json out = nlohmann::json::array();
  const rir::Rigid3d e0 = estimate.cameras[0].base_from_camera;
  const rir::Rigid3d t0 = truth.cameras[0].base_from_camera;
  for (size_t c = 0; c < truth.cameras.size() && c < estimate.cameras.size();
       ++c) {
    const rir::Rigid3d& e = estimate.cameras[c].base_from_camera;
    const rir::Rigid3d& t = truth.cameras[c].base_from_camera;
    const rir::Rigid3d e_rel = e0.Inverse() * e, t_rel = t0.Inverse() * t;
    out.push_back(
        {{"camera", truth.cameras[c].name},
         {"rotation_deg", rir::RotationDistanceDeg(e, t)},
         {"translation_mm", 1000 * (e.translation - t.translation).norm()},
         {"relative_to_cam0_rotation_deg",
          rir::RotationDistanceDeg(e_rel, t_rel)},
         {"relative_to_cam0_translation_mm",
          1000 * (e_rel.translation - t_rel.translation).norm()}});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const bool pairs = argc == 4 && std::string(argv[1]) == "--pairs";
  if (pairs) {
    --argc;
    ++argv;
  }
  if (argc != 3) {
    std::cerr << "usage: rir_eval_sfm [--pairs] DATASET RESULT_DIR\n";
    return 2;
  }
  auto reader = rir::OpenDataset(argv[1], {});
  if (!reader.ok()) return Fail(reader.status());
  rir::Trajectory truth;
  std::map<int64_t, rir::Rigid3d> truth_by_tick, truth_by_stamp;
  // Poses and stamps come from the dataset's metadata, never its images, so
  // DATASET may be a truth folder without images (sim/WriteGroundTruth,
  // graphs/train_sfm_sim.yaml); frame i has tick i (dataset.h).
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    const std::optional<rir::Rigid3d> pose = (*reader)->world_from_base(i);
    if (pose) {
      const double stamp = (*reader)->timestamp_s(i);
      truth.entries.push_back({stamp, *pose});
      truth_by_tick[i] = *pose;
      truth_by_stamp[rir::sfm::StampKey(stamp)] = *pose;
    }
  }
  const std::string dir = argv[2];
  auto estimate = rir::ReadTumTrajectory(dir + "/trajectory.txt");
  if (!estimate.ok()) return Fail(estimate.status());
  nlohmann::json j;
  j["dataset"] = argv[1];
  j["frames"] = (*reader)->num_frames();
  j["placed_frames"] = estimate->entries.size();
  auto ate = rir::ComputeAte(truth, *estimate);
  const bool has_true_rig = (*reader)->ground_truth().true_rig;
  if (ate.ok()) {
    j["ate_rmse_m"] = ate->rmse_m;
    j["ate_max_m"] = ate->max_m;
  } else if (has_true_rig) {
    // The base positions of a short slice of a training scan (one straight
    // sweep of stops) lie on a line, which leaves the alignment's roll about
    // it free; the camera-0 positions circle each stop, so the camera-0 ATE
    // below still holds. Report why the base ATE is missing instead.
    j["ate_error"] = ate.status().ToString();
  } else {
    return Fail(ate.status());
  }
  auto rpe = rir::ComputeRpe(truth, *estimate);
  if (rpe.ok()) {
    j["rpe_translation_rmse_m"] = rpe->translation_rmse_m;
    j["rpe_rotation_rmse_deg"] = rpe->rotation_rmse_deg;
  }
  if (has_true_rig) {
    auto rig = rir::ReadRigYaml(dir + "/rig.yaml");
    if (!rig.ok()) return Fail(rig.status());
    j["extrinsics_calibrated"] = RigErrors(*rig, (*reader)->true_rig());
    j["extrinsics_nominal"] =
        RigErrors((*reader)->rig(), (*reader)->true_rig());
    const rir::Rigid3d est0 = rig->cameras[0].base_from_camera;
    const rir::Rigid3d true0 =
        (*reader)->true_rig().cameras[0].base_from_camera;
    rir::Trajectory truth_cam0 = truth, estimate_cam0 = *estimate;
    for (auto& e : truth_cam0.entries) e.pose = e.pose * true0;
    for (auto& e : estimate_cam0.entries) e.pose = e.pose * est0;
    auto ate0 = rir::ComputeAte(truth_cam0, estimate_cam0);
    if (!ate0.ok()) return Fail(ate0.status());
    j["ate_camera0_rmse_m"] = ate0->rmse_m;
    j["ate_camera0_max_m"] = ate0->max_m;
  }
  if (pairs) {
    auto p = rir::sfm::EvaluatePairs(dir + "/report.json",
                                     (*reader)->true_rig(), truth_by_tick,
                                     truth_by_stamp);
    if (!p.ok()) return Fail(p.status());
    j["pairs"] = *p;
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}
