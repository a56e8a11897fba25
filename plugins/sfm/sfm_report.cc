// SfmOptions checks and the diagnostics report of a run.
#include <nlohmann/json.hpp>
#include <sstream>

#include "plugins/sfm/panoramic_sfm.h"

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

}  // namespace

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
  if (loop_candidates_per_image < 0) {
    return Violated("loop_candidates_per_image", loop_candidates_per_image,
                    "loop_candidates_per_image >= 0");
  }
  if (max_matches_per_pair < 3) {
    return Violated("max_matches_per_pair", max_matches_per_pair,
                    "max_matches_per_pair >= 3");
  }
  if (!(max_frame_median_error_m > 0)) {
    return Violated("max_frame_median_error_m", max_frame_median_error_m,
                    "max_frame_median_error_m > 0");
  }
  if (num_threads < 1) return Violated("num_threads", num_threads, ">= 1");
  RIR_RETURN_IF_ERROR(pairwise.Check().WithContext("SfmOptions.pairwise"));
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
  nlohmann::json loops = nlohmann::json::array();
  for (const PairRecord& p : pairs) {
    ++tried[p.loop];
    accepted[p.loop] += p.accepted;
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
                {"loop_accepted", accepted[1]}};
  j["loop_pairs"] = loops;
  j["segments"] = nlohmann::json::array();
  for (const BundleSummary& s : segment_summaries) {
    j["segments"].push_back(SummaryJson(s));
  }
  j["global_bundle_adjustment"] = SummaryJson(global_summary);
  nlohmann::json flagged = nlohmann::json::array();
  for (size_t n = 0; n < world_from_base.size(); ++n) {
    if (!world_from_base[n]) {
      flagged.push_back({{"frame", n}, {"reason", flag_reason[n]}});
    }
  }
  j["frames"] = world_from_base.size();
  j["flagged_frames"] = flagged;
  j["map_points"] = map_points_world.size();
  j["time_s"] = {{"pairwise", time_pairwise_s},
                 {"loops", time_loops_s},
                 {"bundle", time_bundle_s}};
  return j.dump(2);
}

}  // namespace rir::sfm
