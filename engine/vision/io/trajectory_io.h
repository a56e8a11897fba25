#pragma once
// Pose and trajectory text formats.
//
// TUM RGB-D trajectory: one pose per line, "timestamp tx ty tz qx qy qz qw"
// (8 numbers, metres, unit quaternion), '#' starts a comment line, blank
// lines are ignored. Timestamps must increase strictly; the first line that
// breaks this is reported by number. The pose is b_from_a as the owner of
// the file says (world_from_base in rig sequences).
//
// Open3D .log trajectory: per pose a header line "id id n" (three integers)
// then a 4x4 camera-to-world matrix in four lines.
//
// Matrix text files (7-Scenes pose.txt, camera-intrinsics.txt): whitespace
// separated numbers, an exact number of rows and columns.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

// Parses TUM text; `source` names the file in messages ("path:line: ...").
StatusOr<Trajectory> ParseTumTrajectory(const std::string& text,
                                        const std::string& source);
StatusOr<Trajectory> ReadTumTrajectory(const std::string& path);

// Full-precision TUM text (timestamps with microseconds, poses 9 digits).
std::string FormatTumTrajectory(const Trajectory& trajectory,
                                const std::string& header_comment = "");
// Writes atomically. Fails on non-increasing timestamps.
Status WriteTumTrajectory(const Trajectory& trajectory, const std::string& path,
                          const std::string& header_comment = "");

struct Open3dLogEntry {
  int64_t id0 = 0, id1 = 0, count = 0;  // the header line's three integers
  Rigid3d pose;                         // world_from_camera
};
StatusOr<std::vector<Open3dLogEntry>> ReadOpen3dLog(const std::string& path);
// Parses the same from text; `source` names the file in messages.
StatusOr<std::vector<Open3dLogEntry>> ParseOpen3dLog(const std::string& text,
                                                     const std::string& source);

// Reads a matrix of exactly rows x cols numbers, one row per non-empty line
// ('#' comment lines skipped). "pose.txt: expected 4 rows of 4 numbers,
// found 3 rows" on mismatch.
StatusOr<Eigen::MatrixXd> ReadMatrixFile(const std::string& path, int rows,
                                         int cols);
// Parses the same from text; `source` names the origin in messages.
StatusOr<Eigen::MatrixXd> ParseMatrix(const std::string& text,
                                      const std::string& source, int rows,
                                      int cols);

// A 4x4 rigid pose file: bottom row must be 0 0 0 1, rotation orthonormal
// within 1e-3 (re-orthonormalised), all finite.
StatusOr<Rigid3d> ReadPoseMatrixFile(const std::string& path);
// Checks and converts a 4x4 matrix; `source` names it in messages.
StatusOr<Rigid3d> PoseFromMatrix(const Eigen::Matrix4d& m,
                                 const std::string& source);

// frames.txt of a rig sequence (rig_sequence_writer.h): one line per tick,
// "tick timestamp_s"; ticks >= 0 and increasing, timestamps finite and
// increasing strictly; blank and '#' comment lines are skipped. Errors read
// "source:LINE: what is wrong".
struct FrameStamps {
  std::vector<int64_t> ticks;
  std::vector<double> stamps_s;  // one per tick
  std::vector<int> lines;        // the text's line (from 1) of each tick
};
StatusOr<FrameStamps> ParseFramesTxt(const std::string& text,
                                     const std::string& source);

// The whole file as a string; kNotFound naming the path.
StatusOr<std::string> ReadTextFile(const std::string& path);

}  // namespace rir
