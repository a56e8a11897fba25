#pragma once
// Checks of a finished run read back (annotation/ReadSfm,
// annotation/ReadPlace) against the frames it is for.

#include <string>

#include "engine/runtime/node.h"
#include "engine/runtime/status.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/types.h"

namespace rir::annotation {

// `rig` (read from `rig_path`) must have the cameras of `sequence_rig`
// (names and image sizes, in order); `sequence` names the frames in the
// message.
Status CheckRigAgainst(const Rig& rig, const Rig& sequence_rig,
                       const std::string& rig_path,
                       const std::string& sequence);

// At least one pose of `trajectory` must be at a frame's timestamp, else
// the file belongs to another sequence. Frames that get no pose the way the
// annotation nodes look it up are counted and named on `ctx` (counters
// frames_with_pose, frames_interpolated, frames_unplaced; node status and
// stderr).
Status CheckPosesAgainst(const Trajectory& trajectory,
                         const FrameSequence& frames,
                         const std::string& trajectory_path, NodeContext& ctx);

}  // namespace rir::annotation
