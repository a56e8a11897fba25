// Pose-graph initialisation stage of RunPanoramicSfm (sfm_pipeline.h,
// pose_graph.h) and the debug dumps of the stages.

#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/vision/trajectory_io.h"
#include "plugins/sfm/sfm_pipeline.h"

namespace rir::sfm::internal {

StatusOr<PoseGraphSummary> Pipeline::SolvePoseGraph(std::vector<Edge*>* used) {
  std::vector<PoseGraphEdge> graph;
  used->clear();
  int anchor = -1;
  for (int n = 0; n < num_frames_ && anchor < 0; ++n) {
    if (poses_[n]) anchor = n;
  }
  for (Edge& e : edges_) {
    const PairRecord& r = e.record;
    if (!r.accepted || !poses_[r.frame_a] || !poses_[r.frame_b]) continue;
    // The pair's base motion through the nominal rig (what Predict uses).
    const Rigid3d& ba = rig_.cameras[r.camera_a].base_from_camera;
    const Rigid3d& bb = rig_.cameras[r.camera_b].base_from_camera;
    graph.push_back(
        {r.frame_a, r.frame_b, ba * e.a_from_b * bb.Inverse(), r.loop});
    used->push_back(&e);
  }
  PoseGraphOptions po = options_.pose_graph_options;
  po.planar = options_.planar;
  po.base_height_m = options_.base_height_m;
  po.num_threads = options_.num_threads;
  RIR_ASSIGN_OR_RETURN(PoseGraphSummary summary,
                       OptimizePoseGraph(po, graph, {anchor}, &poses_));
  result_.pose_graph_summaries.push_back(summary);
  return summary;
}

Status Pipeline::InitialisePoses() {
  if (!options_.pose_graph) return Status::Ok();
  std::vector<Edge*> used;
  RIR_RETURN_IF_ERROR(SolvePoseGraph(&used).status());
  // Pairs the adjusted graph contradicts grossly are false alignments; the
  // rest is left to bundle adjustment and its rejection rounds.
  int rejected = 0;
  for (Edge* e : used) {
    PairRecord& r = e->record;
    const Rigid3d& ba = rig_.cameras[r.camera_a].base_from_camera;
    const Rigid3d& bb = rig_.cameras[r.camera_b].base_from_camera;
    const PoseGraphEdge g{r.frame_a, r.frame_b,
                          ba * e->a_from_b * bb.Inverse()};
    const PoseGraphError err =
        EdgeError(g, options_.planar, *poses_[r.frame_a], *poses_[r.frame_b]);
    if (err.translation_m <= options_.pose_graph_max_error_m &&
        err.rotation_deg <= options_.pose_graph_max_error_deg) {
      continue;
    }
    r.accepted = false;
    std::ostringstream m;
    m << "pose graph error " << err.translation_m << " m / " << err.rotation_deg
      << " deg > pose_graph_max_error";
    r.failure = m.str();
    ++rejected;
  }
  result_.pose_graph_rejected += rejected;
  if (rejected == 0) return Status::Ok();
  // Dropping pairs may disconnect frames: chain again from the remaining
  // pairs and adjust the graph once more.
  ChainInitialPoses();
  return SolvePoseGraph(&used).status();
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

}  // namespace rir::sfm::internal
