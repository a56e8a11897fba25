// Trajectory and pose text (engine/vision/io/trajectory_io.h): TUM
// trajectories (groundtruth.txt, SfM's trajectory.txt), Open3D .log
// trajectories and 4x4 pose matrices (7-Scenes pose.txt). An accepted TUM
// trajectory has strictly increasing stamps and reads back after
// FormatTumTrajectory.

#include <cmath>
#include <cstdint>
#include <string>

#include "engine/vision/io/trajectory_io.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using rir::fuzz::Require;
  const std::string text = rir::fuzz::Text(data, size);
  auto tum = rir::ParseTumTrajectory(text, "trajectory.txt");
  if (!tum.ok()) {
    rir::fuzz::RequireNamesFile(tum.status().ToString(), "trajectory.txt");
  } else {
    for (size_t i = 1; i < tum->entries.size(); ++i) {
      Require(tum->entries[i].timestamp_s > tum->entries[i - 1].timestamp_s,
              "TUM stamps increase");
    }
    auto again =
        rir::ParseTumTrajectory(rir::FormatTumTrajectory(*tum), "again.txt");
    Require(again.ok(), "a written trajectory reads back");
    Require(again->entries.size() == tum->entries.size(),
            "a written trajectory reads back every pose");
  }
  auto log = rir::ParseOpen3dLog(text, "trajectory.log");
  if (!log.ok()) {
    rir::fuzz::RequireNamesFile(log.status().ToString(), "trajectory.log");
  }
  auto matrix = rir::ParseMatrix(text, "pose.txt", 4, 4);
  if (!matrix.ok()) {
    rir::fuzz::RequireNamesFile(matrix.status().ToString(), "pose.txt");
  } else {
    auto pose = rir::PoseFromMatrix(Eigen::Matrix4d(*matrix), "pose.txt");
    if (!pose.ok()) {
      rir::fuzz::RequireNamesFile(pose.status().ToString(), "pose.txt");
    }
  }
  return 0;
}
