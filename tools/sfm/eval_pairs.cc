// rir_eval_sfm --pairs: every pair the SfM aligned (report.json
// `aligned_pairs`) against the ground truth. For a pair (frame a, camera a)
// <- (frame b, camera b) the true a_from_b is
//   (world_from_base_a * base_from_cam_a)^-1 * world_from_base_b *
//   base_from_cam_b
// with the dataset's true rig; a pair whose estimate is off by more than
// `max_error_m` or `max_error_deg` is false. Prints, per kind of pair
// (consecutive same camera, cross-camera neighbour, loop), how many were
// aligned, how many of them are false, and how many of the false and the
// true ones the SfM finally kept; then the false pairs it kept, worst first.
#include "tools/sfm/eval_pairs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

namespace rir::sfm {
namespace {

struct PairError {
  nlohmann::json pair;
  double error_m = 0, error_deg = 0;
  double frames_apart_m = 0;  // true distance between the two bases
  bool is_false = false;
};

const char* Kind(const nlohmann::json& p) {
  if (p.at("loop").get<bool>()) return "loop";
  return p.at("camera_a") == p.at("camera_b") ? "consecutive_same_camera"
                                              : "neighbour_cross_camera";
}

}  // namespace

int64_t StampKey(double stamp_s) { return std::llround(stamp_s * 1e6); }

StatusOr<nlohmann::json> EvaluatePairs(
    const std::string& report_path, const Rig& true_rig,
    const std::map<int64_t, Rigid3d>& world_from_base_by_tick,
    const std::map<int64_t, Rigid3d>& world_from_base_by_stamp,
    double max_error_m, double max_error_deg, int max_listed) {
  std::ifstream in(report_path);
  if (!in) return NotFoundError(report_path + ": cannot open");
  nlohmann::json report;
  try {
    in >> report;
  } catch (const std::exception& e) {
    return InvalidArgumentError(report_path + ": not JSON: " + e.what());
  }
  if (!report.contains("aligned_pairs")) {
    return InvalidArgumentError(report_path +
                                ": no aligned_pairs (written by an older "
                                "sfm/PanoramicSfm)");
  }
  std::vector<PairError> errors;
  try {
    for (const nlohmann::json& p : report["aligned_pairs"]) {
      const bool by_stamp = p.contains("stamp_a_s") && p.contains("stamp_b_s");
      const std::map<int64_t, Rigid3d>& truth =
          by_stamp ? world_from_base_by_stamp : world_from_base_by_tick;
      const auto a = by_stamp
                         ? truth.find(StampKey(p.at("stamp_a_s").get<double>()))
                         : truth.find(p.at("tick_a").get<int64_t>());
      const auto b = by_stamp
                         ? truth.find(StampKey(p.at("stamp_b_s").get<double>()))
                         : truth.find(p.at("tick_b").get<int64_t>());
      const int ca = p.at("camera_a"), cb = p.at("camera_b");
      if (a == truth.end() || b == truth.end() ||
          ca >= static_cast<int>(true_rig.cameras.size()) ||
          cb >= static_cast<int>(true_rig.cameras.size())) {
        return InvalidArgumentError(report_path + ": pair " + p.dump() +
                                    " has no ground truth in the dataset");
      }
      const Rigid3d a_from_b_true =
          (a->second * true_rig.cameras[ca].base_from_camera).Inverse() *
          b->second * true_rig.cameras[cb].base_from_camera;
      const auto& q = p.at("a_from_b_q_wxyz");
      const auto& t = p.at("a_from_b_t_m");
      const Rigid3d estimate(Eigen::Quaterniond(q[0], q[1], q[2], q[3]),
                             Eigen::Vector3d(t[0], t[1], t[2]));
      PairError e;
      e.pair = p;
      e.error_m = (estimate.translation - a_from_b_true.translation).norm();
      e.error_deg = RotationDistanceDeg(estimate, a_from_b_true);
      e.frames_apart_m = (a->second.translation - b->second.translation).norm();
      e.is_false = e.error_m > max_error_m || e.error_deg > max_error_deg;
      errors.push_back(std::move(e));
    }
  } catch (const std::exception& ex) {
    return InvalidArgumentError(report_path +
                                ": malformed aligned_pairs: " + ex.what());
  }
  nlohmann::json out;
  out["max_error_m"] = max_error_m;
  out["max_error_deg"] = max_error_deg;
  std::map<std::string, std::map<std::string, int>> counts;
  std::vector<const PairError*> kept_false;
  std::vector<double> true_errors_m;
  for (const PairError& e : errors) {
    auto& c = counts[Kind(e.pair)];
    const bool kept = e.pair.at("accepted").get<bool>();
    ++c["aligned"];
    if (e.is_false) {
      ++c["false"];
      c["false_kept"] += kept;
      if (kept) kept_false.push_back(&e);
    } else {
      c["true_kept"] += kept;
      c["true_dropped"] += !kept;
      true_errors_m.push_back(e.error_m);
    }
  }
  out["by_kind"] = counts;
  if (!true_errors_m.empty()) {
    std::sort(true_errors_m.begin(), true_errors_m.end());
    out["true_pairs_median_error_m"] = true_errors_m[true_errors_m.size() / 2];
  }
  std::sort(kept_false.begin(), kept_false.end(),
            [](const PairError* x, const PairError* y) {
              return x->error_m > y->error_m;
            });
  out["false_kept"] = kept_false.size();
  nlohmann::json listed = nlohmann::json::array();
  for (int i = 0; i < static_cast<int>(kept_false.size()) && i < max_listed;
       ++i) {
    const PairError& e = *kept_false[i];
    listed.push_back({{"kind", Kind(e.pair)},
                      {"frame_a", e.pair["frame_a"]},
                      {"camera_a", e.pair["camera_a"]},
                      {"frame_b", e.pair["frame_b"]},
                      {"camera_b", e.pair["camera_b"]},
                      {"inliers", e.pair["inliers"]},
                      {"rmse_m", e.pair["rmse_m"]},
                      {"score", e.pair["score"]},
                      {"failure", e.pair["failure"]},
                      {"error_m", e.error_m},
                      {"error_deg", e.error_deg},
                      {"bases_apart_m", e.frames_apart_m}});
  }
  out["false_kept_worst"] = listed;
  // One row per aligned pair, in report order, for threshold studies:
  // [false, kept, error_m, error_deg, depth b in a (overlap, agree,
  // violation), depth a in b (...), rig check (camera pairs, overlap,
  // agree, violation, worst camera pair's agreement)].
  nlohmann::json rows = nlohmann::json::array();
  for (const PairError& e : errors) {
    nlohmann::json row = {e.is_false, e.pair.at("accepted"), e.error_m,
                          e.error_deg};
    for (const char* key : {"depth_b_in_a", "depth_a_in_b", "rig_check"}) {
      if (!e.pair.contains(key)) continue;
      for (const auto& v : e.pair[key]) row.push_back(v);
    }
    rows.push_back(row);
  }
  out["rows"] = rows;
  return out;
}

}  // namespace rir::sfm
