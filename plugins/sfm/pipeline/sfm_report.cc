// SfmOptions checks and the diagnostics report of a run.
#include <cctype>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "plugins/sfm/pipeline/panoramic_sfm.h"

namespace rir::sfm {
namespace {

Status Violated(const char* field, double value, const char* rule) {
  std::ostringstream m;
  m << "Invalid SfmOptions. " << field << " = " << value
    << ". Violated constraint: " << rule;
  return InvalidArgumentError(m.str());
}

nlohmann::json SummaryJson(const BundleSummary& s) {
  return {{"initial_cost", s.initial_cost},
          {"final_cost", s.final_cost},
          {"iterations", s.iterations},
          {"termination", s.termination},
          {"time_s", s.time_s},
          {"frames", s.num_frames},
          {"variable_frames", s.num_variable_frames},
          {"matches", s.num_matches},
          {"inliers", s.num_inliers},
          {"final_rmse_m", s.final_rmse_m},
          {"inlier_rmse_m", s.inlier_rmse_m}};
}

// A failure message with its numbers replaced by '#', so that reasons can be
// counted ("# inliers < min_inliers #").
std::string FailureKind(const std::string& failure) {
  std::string out;
  bool in_number = false;
  for (char ch : failure) {
    const bool digit = std::isdigit(static_cast<unsigned char>(ch)) ||
                       (in_number && (ch == '.' || ch == 'e' || ch == '-'));
    if (digit && !in_number) out += '#';
    if (!digit) out += ch;
    in_number = digit;
  }
  return out;
}

}  // namespace

const char* PairStageName(PairStage stage) {
  switch (stage) {
    case PairStage::kNone:
      return "";
    case PairStage::kAlignment:
      return "alignment";
    case PairStage::kDepthCheck:
      return "depth_check";
    case PairStage::kRigCheck:
      return "rig_check";
    case PairStage::kSequentialConsensus:
      return "sequential_consensus";
    case PairStage::kLoopGate:
      return "loop_gate";
    case PairStage::kPoseGraph:
      return "pose_graph";
    case PairStage::kBundle:
      return "bundle";
  }
  return "?";
}

Status SfmOptions::Check() const {
  if (max_back_frames < 1) {
    return Violated("max_back_frames", max_back_frames, "max_back_frames >= 1");
  }
  if (segment_frames < 2) {
    return Violated("segment_frames", segment_frames, "segment_frames >= 2");
  }
  if (vocabulary_words < 2) {
    return Violated("vocabulary_words", vocabulary_words,
                    "vocabulary_words >= 2");
  }
  if (neighbour_candidates < 0) {
    return Violated("neighbour_candidates", neighbour_candidates,
                    "neighbour_candidates >= 0");
  }
  if (loop_candidates_per_image < 0) {
    return Violated("loop_candidates_per_image", loop_candidates_per_image,
                    "loop_candidates_per_image >= 0");
  }
  if (max_matches_per_pair < 3) {
    return Violated("max_matches_per_pair", max_matches_per_pair,
                    "max_matches_per_pair >= 3");
  }
  if (global_matches_per_pair != 0 && global_matches_per_pair < 3) {
    return Violated("global_matches_per_pair", global_matches_per_pair,
                    "global_matches_per_pair == 0 or >= 3");
  }
  if (!(max_frame_median_error_m > 0)) {
    return Violated("max_frame_median_error_m", max_frame_median_error_m,
                    "max_frame_median_error_m > 0");
  }
  if (!(pixel_sigma_px > 0)) {
    return Violated("pixel_sigma_px", pixel_sigma_px, "pixel_sigma_px > 0");
  }
  if (!(max_pair_median_error_m > 0)) {
    return Violated("max_pair_median_error_m", max_pair_median_error_m,
                    "max_pair_median_error_m > 0");
  }
  if (max_rejection_rounds < 0) {
    return Violated("max_rejection_rounds", max_rejection_rounds,
                    "max_rejection_rounds >= 0");
  }
  if (!(sequential_consensus_m >= 0) || !(sequential_consensus_deg > 0)) {
    return Violated("sequential_consensus_m", sequential_consensus_m,
                    "sequential_consensus_m >= 0 and "
                    "sequential_consensus_deg > 0");
  }
  if (!(pose_graph_max_error_m > 0) || !(pose_graph_max_error_deg > 0)) {
    return Violated("pose_graph_max_error_m", pose_graph_max_error_m,
                    "pose_graph_max_error_m > 0 and "
                    "pose_graph_max_error_deg > 0");
  }
  if (num_threads < 1) return Violated("num_threads", num_threads, ">= 1");
  RIR_RETURN_IF_ERROR(
      pose_graph_options.Check().WithContext("SfmOptions.pose_graph_options"));
  RIR_RETURN_IF_ERROR(loop_gate.Check().WithContext("SfmOptions.loop_gate"));
  RIR_RETURN_IF_ERROR(pairwise.Check().WithContext("SfmOptions.pairwise"));
  RIR_RETURN_IF_ERROR(
      depth_check.Check().WithContext("SfmOptions.depth_check"));
  RIR_RETURN_IF_ERROR(rig_check.Check().WithContext("SfmOptions.rig_check"));
  RIR_RETURN_IF_ERROR(bundle.Check().WithContext("SfmOptions.bundle"));
  return Status::Ok();
}

int SfmResult::num_flagged() const {
  int n = 0;
  for (const auto& p : world_from_base) n += p ? 0 : 1;
  return n;
}

std::string SfmResult::ReportJson() const {
  nlohmann::json j;
  int tried[2] = {0, 0}, accepted[2] = {0, 0};
  int cross_camera[2] = {0, 0};
  std::map<std::string, int> failures;
  nlohmann::json loops = nlohmann::json::array();
  for (const PairRecord& p : pairs) {
    ++tried[p.loop];
    accepted[p.loop] += p.accepted;
    if (p.accepted && p.camera_a != p.camera_b) ++cross_camera[p.loop];
    if (!p.accepted) ++failures[FailureKind(p.failure)];
    if (p.loop && p.accepted) {
      loops.push_back({{"frame_a", p.frame_a},
                       {"camera_a", p.camera_a},
                       {"frame_b", p.frame_b},
                       {"camera_b", p.camera_b},
                       {"score", p.score},
                       {"inliers", p.inliers},
                       {"rmse_m", p.rmse_m}});
    }
  }
  j["pairs"] = {{"consecutive_tried", tried[0]},
                {"consecutive_accepted", accepted[0]},
                {"loop_tried", tried[1]},
                {"loop_accepted", accepted[1]},
                {"consecutive_accepted_cross_camera", cross_camera[0]},
                {"loop_accepted_cross_camera", cross_camera[1]}};
  j["pair_failures"] = failures;
  nlohmann::json aligned = nlohmann::json::array();
  for (const PairRecord& p : pairs) {
    if (!p.aligned) continue;
    auto tick = [&](int frame) -> int64_t {
      return frame < static_cast<int>(ticks.size()) ? ticks[frame] : frame;
    };
    const Eigen::Quaterniond& q = p.a_from_b.rotation;
    const Eigen::Vector3d& t = p.a_from_b.translation;
    aligned.push_back(
        {{"frame_a", p.frame_a},
         {"camera_a", p.camera_a},
         {"frame_b", p.frame_b},
         {"camera_b", p.camera_b},
         {"tick_a", tick(p.frame_a)},
         {"tick_b", tick(p.frame_b)},
         {"loop", p.loop},
         {"accepted", p.accepted},
         {"failure", p.failure},
         {"rejected_by", PairStageName(p.rejected_by)},
         {"inliers", p.inliers},
         {"rmse_m", p.rmse_m},
         {"score", p.score},
         {"a_from_b_q_wxyz", {q.w(), q.x(), q.y(), q.z()}},
         {"a_from_b_t_m", {t.x(), t.y(), t.z()}},
         {"depth_b_in_a",
          {p.depth.b_in_a.overlap, p.depth.b_in_a.agree,
           p.depth.b_in_a.violation}},
         {"depth_a_in_b",
          {p.depth.a_in_b.overlap, p.depth.a_in_b.agree,
           p.depth.a_in_b.violation}},
         {"rig_check",
          {p.rig.camera_pairs, p.rig.pooled.overlap, p.rig.pooled.agree,
           p.rig.pooled.violation, p.rig.worst_agree_fraction}}});
    // Stamps identify the frames in the dataset even when the graph read a
    // subset (frames.stride, first): the ticks are then the subset's.
    if (p.frame_a < static_cast<int>(timestamps_s.size()) &&
        p.frame_b < static_cast<int>(timestamps_s.size())) {
      aligned.back()["stamp_a_s"] = timestamps_s[p.frame_a];
      aligned.back()["stamp_b_s"] = timestamps_s[p.frame_b];
    }
  }
  j["aligned_pairs"] = aligned;
  j["rejected_pairs_per_round"] = rejected_pairs_per_round;
  j["sequential_disagreeing_rejected"] = sequential_disagreeing_rejected;
  j["loop_pairs"] = loops;
  j["segments"] = nlohmann::json::array();
  for (const BundleSummary& s : segment_summaries) {
    j["segments"].push_back(SummaryJson(s));
  }
  j["global_bundle_adjustment"] = SummaryJson(global_summary);
  j["pose_graph"] = nlohmann::json::array();
  for (const PoseGraphSummary& s : pose_graph_summaries) {
    j["pose_graph"].push_back({{"edges", s.num_edges},
                               {"variable_frames", s.num_variable_frames},
                               {"rounds", s.rounds},
                               {"iterations", s.iterations},
                               {"initial_cost", s.initial_cost},
                               {"final_cost", s.final_cost},
                               {"termination", s.termination},
                               {"time_s", s.time_s}});
  }
  j["pose_graph_rejected"] = pose_graph_rejected;
  j["loop_gate"] = {{"stages", loop_gate_stages},
                    {"rejected", loop_gate_rejected},
                    {"bridges", BridgeDecisionsJson(loop_gate_bridges)}};
  nlohmann::json flagged = nlohmann::json::array();
  for (size_t n = 0; n < world_from_base.size(); ++n) {
    if (!world_from_base[n]) {
      flagged.push_back({{"frame", n}, {"reason", flag_reason[n]}});
    }
  }
  j["frames"] = world_from_base.size();
  j["flagged_frames"] = flagged;
  j["map_points"] = map_points_world.size();
  j["time_s"] = {{"vocabulary", time_vocabulary_s},
                 {"pairwise", time_pairwise_s},
                 {"loops", time_loops_s},
                 {"bundle", time_bundle_s}};
  return j.dump(2);
}

nlohmann::json BridgeDecisionsJson(const std::vector<BridgeDecision>& bridges) {
  nlohmann::json out = nlohmann::json::array();
  for (const BridgeDecision& d : bridges) {
    out.push_back({{"stage", d.stage},
                   {"moved", d.moved},
                   {"first_frame", d.first_frame},
                   {"last_frame", d.last_frame},
                   {"frames", d.num_frames},
                   {"loops", d.loops},
                   {"admitted", d.admitted},
                   {"support_inliers", d.support},
                   {"next_support_inliers", d.next_support},
                   {"next_offset_m", d.next_offset_m},
                   {"move_x_m", d.move_x_m},
                   {"move_y_m", d.move_y_m},
                   {"move_yaw_deg", d.move_yaw_deg}});
  }
  return out;
}

}  // namespace rir::sfm
