// rir_sfm_pose_graph REPORT_JSON RIG_YAML OUT_DIR [KEY=VALUE ...]
//
// Replays the pose-graph stage of sfm/PanoramicSfm (pose_graph_init.h) from
// the aligned pairs a run wrote to its report.json, in seconds instead of
// the run's half hour, so that the loop gate and the graph's options can be
// tried on a large place. The pairs the run had accepted when the stage
// started are taken as accepted (the ones it kept, and the ones the pose
// graph, the loop gate or a later rejection round dropped); the frames are
// chained from them through RIG_YAML (the nominal rig the run started
// from), the stage runs with the options below, and OUT_DIR receives
//  - trajectory.txt: the adjusted base poses (TUM, placed frames only);
//  - rig.yaml: a copy of RIG_YAML;
//  - report.json: the input report, aligned_pairs' `accepted`, `failure`
//    and `rejected_by` replaced by the replay's, plus `replay` (options,
//    counts, solves),
// which `rir_eval_sfm DATASET OUT_DIR --pairs` scores like a run's output.
//
// KEY=VALUE: planar (true), base_height_m (0), gate (true),
// first_gap_frames (50), gap_step (2), tolerance_m (0.25), per_m (0.1),
// tolerance_deg (8), bridge_margin (2), sigma_m (0.01), sigma_deg (0.5),
// max_error_m (0.25), max_error_deg (8), threads (2), start (a TUM file, e.g. a
// run's debug_dir/chain_0.txt: the initial poses by stamp instead of chaining).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "engine/runtime/report.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"
#include "plugins/sfm/pose_graph/pose_graph_init.h"

namespace {

using rir::Status;
using rir::StatusOr;
using namespace rir::sfm;  // NOLINT: a tool's main

int Fail(const std::string& m) {
  std::cerr << "rir_sfm_pose_graph: " << m << "\n";
  return 1;
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// The options from KEY=VALUE words; unknown keys and bad numbers are errors.
Status ParseOptions(int argc, char** argv, PoseGraphInitOptions* o,
                    std::string* start) {
  for (int i = 4; i < argc; ++i) {
    const std::string word = argv[i];
    const size_t eq = word.find('=');
    if (eq == std::string::npos) {
      return rir::InvalidArgumentError("argument '" + word +
                                       "' is not KEY=VALUE");
    }
    const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
    auto flag = [&](bool* out) -> Status {
      if (value != "true" && value != "false") {
        return rir::InvalidArgumentError(key + "=" + value +
                                         ": expected true or false");
      }
      *out = value == "true";
      return Status::Ok();
    };
    if (key == "start") {
      *start = value;
      continue;
    }
    double v = 0;
    if (key != "planar" && key != "gate") {
      try {
        size_t used = 0;
        v = std::stod(value, &used);
        if (used != value.size()) throw std::invalid_argument(value);
      } catch (const std::exception&) {
        return rir::InvalidArgumentError(key + "=" + value + ": not a number");
      }
    }
    if (key == "planar") {
      RIR_RETURN_IF_ERROR(flag(&o->graph.planar));
    } else if (key == "gate") {
      RIR_RETURN_IF_ERROR(flag(&o->gate.enabled));
    } else if (key == "base_height_m") {
      o->graph.base_height_m = v;
    } else if (key == "first_gap_frames") {
      o->gate.first_gap_frames = static_cast<int>(v);
    } else if (key == "gap_step") {
      o->gate.gap_step = v;
    } else if (key == "tolerance_m") {
      o->gate.tolerance_m = v;
    } else if (key == "per_m") {
      o->gate.tolerance_per_m = v;
    } else if (key == "tolerance_deg") {
      o->gate.tolerance_deg = v;
    } else if (key == "bridge_margin") {
      o->gate.bridge_margin = v;
    } else if (key == "sigma_m") {
      o->graph.translation_sigma_m = v;
    } else if (key == "sigma_deg") {
      o->graph.rotation_sigma_deg = v;
    } else if (key == "max_error_m") {
      o->max_error_m = v;
    } else if (key == "max_error_deg") {
      o->max_error_deg = v;
    } else if (key == "threads") {
      o->graph.num_threads = static_cast<int>(v);
    } else {
      return rir::InvalidArgumentError("unknown key '" + key + "'");
    }
  }
  return Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: rir_sfm_pose_graph REPORT_JSON RIG_YAML OUT_DIR "
                 "[KEY=VALUE ...]\n(see the comment of pose_graph_main.cc "
                 "for the keys)\n";
    return 2;
  }
  const std::string report_path = argv[1], rig_path = argv[2], out = argv[3];
  PoseGraphInitOptions options;
  std::string start;
  if (Status s = ParseOptions(argc, argv, &options, &start); !s.ok()) {
    return Fail(s.message());
  }
  StatusOr<rir::Rig> rig = rir::ReadRigYaml(rig_path);
  if (!rig.ok()) return Fail(rig.status().message());
  std::ifstream in(report_path);
  if (!in) return Fail(report_path + ": cannot open");
  nlohmann::json report;
  std::vector<PairRecord> records;
  std::map<int, double> stamp_of_frame;
  try {
    in >> report;
    if (!report.contains("aligned_pairs")) {
      return Fail(report_path +
                  ": no aligned_pairs (not a PanoramicSfm "
                  "report, or an older one)");
    }
    for (const nlohmann::json& p : report["aligned_pairs"]) {
      PairRecord r;
      r.frame_a = p.at("frame_a");
      r.frame_b = p.at("frame_b");
      r.camera_a = p.at("camera_a");
      r.camera_b = p.at("camera_b");
      r.loop = p.at("loop");
      r.inliers = p.at("inliers");
      // Accepted when the stage started: kept, or dropped by the stage or
      // by a later rejection round. Reports without `rejected_by` are read
      // by the failure messages of those stages.
      bool dropped_later = false;
      if (p.contains("rejected_by")) {
        const std::string by = p.at("rejected_by");
        dropped_later =
            by == "loop_gate" || by == "pose_graph" || by == "bundle";
      } else {
        const std::string failure = p.at("failure");
        dropped_later = StartsWith(failure, "pose graph error") ||
                        StartsWith(failure, "loop gate") ||
                        StartsWith(failure, "median error");
      }
      r.accepted = p.at("accepted").get<bool>() || dropped_later;
      r.aligned = true;
      const auto& q = p.at("a_from_b_q_wxyz");
      const auto& t = p.at("a_from_b_t_m");
      r.a_from_b = rir::Rigid3d(Eigen::Quaterniond(q[0], q[1], q[2], q[3]),
                                Eigen::Vector3d(t[0], t[1], t[2]));
      const int ncam = static_cast<int>(rig->cameras.size());
      if (r.frame_a < 0 || r.frame_b < 0 || r.camera_a < 0 || r.camera_b < 0 ||
          r.camera_a >= ncam || r.camera_b >= ncam) {
        return Fail(report_path + ": pair " + p.dump() +
                    " names a frame < 0 or a camera not in " + rig_path);
      }
      stamp_of_frame[r.frame_a] = p.at("stamp_a_s");
      stamp_of_frame[r.frame_b] = p.at("stamp_b_s");
      records.push_back(std::move(r));
    }
  } catch (const std::exception& e) {
    return Fail(report_path + ": malformed: " + e.what());
  }
  if (records.empty()) return Fail(report_path + ": no aligned pairs");
  const int num_frames = stamp_of_frame.rbegin()->first + 1;
  std::vector<PairRecord*> pairs;
  for (PairRecord& r : records) pairs.push_back(&r);
  const int anchor = stamp_of_frame.begin()->first;
  std::vector<std::optional<rir::Rigid3d>> poses(num_frames);
  poses[anchor] = rir::Pose2d{}.ToRigid3d(
      options.graph.planar ? options.graph.base_height_m : 0.0);
  const BasePredictor predict{*rig, options.graph.planar,
                              options.graph.base_height_m};
  int chained = 0;
  if (start.empty()) {
    // As the run does: the sequential pairs first (ChainInitialPoses runs
    // before the loops exist), then the loops place what is left.
    std::vector<PairRecord*> sequential;
    for (PairRecord* r : pairs) {
      if (!r->loop) sequential.push_back(r);
    }
    chained = PlaceFramesByPairs(predict, sequential, &poses) + 1;
    chained += PlaceFramesByPairs(predict, pairs, &poses);
  } else {
    StatusOr<rir::Trajectory> t = rir::ReadTumTrajectory(start);
    if (!t.ok()) return Fail(t.status().message());
    std::map<long long, int> frame_of_stamp;  // stamps in microseconds
    for (const auto& [frame, stamp] : stamp_of_frame) {
      frame_of_stamp[std::llround(stamp * 1e6)] = frame;
    }
    poses.assign(num_frames, std::nullopt);
    for (const auto& e : t->entries) {
      auto it = frame_of_stamp.find(std::llround(e.timestamp_s * 1e6));
      if (it == frame_of_stamp.end()) continue;
      poses[it->second] = e.pose;
      ++chained;
    }
    if (!poses[anchor]) {
      return Fail(start + ": no pose for the first frame (stamp " +
                  std::to_string(stamp_of_frame.begin()->second) + " s)");
    }
  }
  StatusOr<PoseGraphInitResult> result =
      InitialiseByPoseGraph(predict, options, true, anchor, pairs, &poses);
  if (!result.ok()) return Fail(result.status().message());

  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return Fail(out + ": " + ec.message());
  rir::Trajectory trajectory;
  int placed = 0;
  for (int n = 0; n < num_frames; ++n) {
    if (!poses[n] || !stamp_of_frame.count(n)) continue;
    ++placed;
    trajectory.entries.push_back({stamp_of_frame[n], *poses[n]});
  }
  Status s =
      rir::WriteTumTrajectory(trajectory, out + "/trajectory.txt",
                              "rir_sfm_pose_graph replay of " + report_path);
  if (!s.ok()) return Fail(s.message());
  std::filesystem::copy_file(rig_path, out + "/rig.yaml",
                             std::filesystem::copy_options::overwrite_existing,
                             ec);
  if (ec) return Fail(out + "/rig.yaml: " + ec.message());
  for (size_t i = 0; i < records.size(); ++i) {
    nlohmann::json& p = report["aligned_pairs"][i];
    p["accepted"] = records[i].accepted;
    // The run's failure stays for the pairs the stage never saw.
    if (records[i].accepted) {
      p["failure"] = "";
      p["rejected_by"] = "";
    } else if (!records[i].failure.empty()) {
      p["failure"] = records[i].failure;
      p["rejected_by"] = PairStageName(records[i].rejected_by);
    }
  }
  double time_s = 0;
  for (const PoseGraphSummary& p : result->summaries) time_s += p.time_s;
  report["replay"] = {{"chained_frames", chained},
                      {"placed_frames", placed},
                      {"gate_stages", result->gate_stages},
                      {"gate_rejected", result->gate_rejected},
                      {"rejected", result->rejected},
                      {"solves", result->summaries.size()},
                      {"time_s", time_s},
                      {"bridges", BridgeDecisionsJson(result->bridges)}};
  s = rir::WriteFileAtomically(out + "/report.json", report.dump(1) + "\n");
  if (!s.ok()) return Fail(s.message());
  for (const BridgeDecision& d : result->bridges) {
    std::cout << "stage " << d.stage << ": frames " << d.first_frame << "-"
              << d.last_frame << " (" << d.num_frames << ") "
              << (d.moved ? "moved" : "left unplaced") << ", " << d.loops
              << " loops to the anchor's part, support " << d.support
              << " inliers against " << d.next_support << " (at "
              << d.next_offset_m << " m); admitted " << d.admitted << ", move "
              << d.move_x_m << " m, " << d.move_y_m << " m, " << d.move_yaw_deg
              << " deg\n";
  }
  std::cout << "chained " << chained
            << " frames; loop gate: " << result->gate_stages << " solves, "
            << result->gate_rejected << " loops refused; final check dropped "
            << result->rejected << " pairs; " << placed
            << " frames placed; pose graph " << time_s << " s in "
            << result->summaries.size() << " solves\n";
  return 0;
}
