#pragma once
// Ground-truth check of the pairs an SfM run aligned (rir_eval_sfm --pairs):
// which accepted alignments are false, by kind of pair. See eval_pairs.cc.

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir::sfm {

// Reads `report_path` (report.json of sfm/WriteSfm, with `aligned_pairs`)
// and compares each pair's estimated a_from_b with the truth from
// `true_rig` and the dataset's poses: found by the pair's frame stamps
// (`stamp_a_s`, `stamp_b_s`; key: the stamp in whole microseconds, see
// StampKey) in `world_from_base_by_stamp`, which holds for runs on a subset
// of the frames (frames.stride), or, for reports without stamps, by tick in
// `world_from_base_by_tick`. A pair is false when its error
// exceeds max_error_m or max_error_deg. Returns counts per kind and the
// `max_listed` worst false pairs the run kept. Errors name the file and
// what is missing (no aligned_pairs, a tick without ground truth).
StatusOr<nlohmann::json> EvaluatePairs(
    const std::string& report_path, const Rig& true_rig,
    const std::map<int64_t, Rigid3d>& world_from_base_by_tick,
    const std::map<int64_t, Rigid3d>& world_from_base_by_stamp,
    double max_error_m = 0.05, double max_error_deg = 2.0, int max_listed = 40);

// The key of a timestamp in world_from_base_by_stamp: whole microseconds.
int64_t StampKey(double stamp_s);

}  // namespace rir::sfm
