// Pose-graph initialisation stage of RunPanoramicSfm (sfm_pipeline.h,
// pose_graph.h) and the debug dumps of the stages.

#include <filesystem>

#include "engine/runtime/report.h"
#include "engine/vision/io/trajectory_io.h"
#include "plugins/sfm/pose_graph/pose_graph_init.h"
#include "plugins/sfm/pipeline/sfm_pipeline.h"

namespace rir::sfm::internal {

Status Pipeline::InitialisePoses() {
  if (!options_.pose_graph) return Status::Ok();
  int anchor = -1;
  for (int n = 0; n < num_frames_ && anchor < 0; ++n) {
    if (poses_[n]) anchor = n;
  }
  if (anchor < 0) return Status::Ok();  // nothing placed: nothing to adjust
  PoseGraphInitOptions o;
  o.graph = options_.pose_graph_options;
  o.graph.planar = options_.planar;
  o.graph.base_height_m = options_.base_height_m;
  o.graph.num_threads = options_.num_threads;
  o.gate = options_.loop_gate;
  o.max_error_m = options_.pose_graph_max_error_m;
  o.max_error_deg = options_.pose_graph_max_error_deg;
  Stage(loops_gated_ ? "pose graph, round " + std::to_string(round_ + 1)
                     : "pose graph and loop gate");
  // The gate runs once, before the first adjustment; the solves after the
  // rejection rounds keep the loops it admitted.
  RIR_ASSIGN_OR_RETURN(PoseGraphInitResult r,
                       InitialiseByPoseGraph(Predictor(), o, !loops_gated_,
                                             anchor, Records(), &poses_));
  loops_gated_ = true;
  for (const PoseGraphSummary& s : r.summaries) {
    result_.pose_graph_summaries.push_back(s);
  }
  result_.loop_gate_stages += r.gate_stages;
  result_.loop_gate_rejected += r.gate_rejected;
  result_.loop_gate_bridges.insert(result_.loop_gate_bridges.end(),
                                   r.bridges.begin(), r.bridges.end());
  result_.pose_graph_rejected += r.rejected;
  for (int n = 0; n < num_frames_; ++n) {
    if (!poses_[n] && reasons_[n].empty()) {
      reasons_[n] =
          "disconnected from the anchor frame once the pose graph "
          "dropped the pairs it contradicts";
    }
  }
  return Status::Ok();
}

Status Pipeline::DumpStage(const std::string& name, bool adjusted) const {
  if (options_.debug_dir.empty()) return Status::Ok();
  std::error_code ec;
  std::filesystem::create_directories(options_.debug_dir, ec);
  if (ec) {
    return InternalError("PanoramicSfm debug_dir " + options_.debug_dir + ": " +
                         ec.message());
  }
  Trajectory t;
  for (int n = 0; n < num_frames_; ++n) {
    if (!poses_[n]) continue;
    const Rigid3d& pose = adjusted ? state_.world_from_base[n] : *poses_[n];
    if (!t.entries.empty() &&
        frames_[n]->timestamp_s <= t.entries.back().timestamp_s) {
      continue;  // TUM needs increasing stamps; the dump skips repeats
    }
    t.entries.push_back({frames_[n]->timestamp_s, pose});
  }
  return WriteTumTrajectory(t, options_.debug_dir + "/" + name + ".txt",
                            "rir PanoramicSfm stage " + name);
}

Status Pipeline::DumpPairs(const std::string& name) const {
  if (options_.debug_dir.empty()) return Status::Ok();
  SfmResult partial;
  for (const FrameKeypoints* f : frames_) {
    partial.ticks.push_back(f->tick);
    partial.timestamps_s.push_back(f->timestamp_s);
  }
  for (const Edge& e : edges_) partial.pairs.push_back(e.record);
  // DumpStage made the folder.
  return WriteFileAtomically(options_.debug_dir + "/" + name + ".json",
                             partial.ReportJson());
}

}  // namespace rir::sfm::internal
