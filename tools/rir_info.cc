// rir info PATH — what a dataset folder is: format, cameras, frame count,
// duration, which ground truth is present.

#include <cstdio>
#include <iostream>

#include "engine/vision/io/dataset.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {

int CmdInfo(int argc, char** argv) {
  std::vector<std::string> paths;
  std::string format = "auto";
  ArgParser args("info", "info [--format F] PATH",
                 "Prints what a dataset folder holds: the format detected, "
                 "the cameras, the frame count and duration, and which "
                 "ground truth is present.");
  args.Option("format", "F", &format,
              "auto (default), rig_sequence, tum, frame_folder, apc, icl");
  args.Positionals("PATH", 1, 1, &paths, "dataset folder");
  args.Epilog(
      "Example:\n  rir info ../shared/data/real/7scenes-redkitchen-a\n");
  if (std::optional<int> code = args.Parse(argc, argv)) return *code;

  StatusOr<std::unique_ptr<DatasetReader>> reader =
      OpenDataset(paths[0], {}, format);
  if (!reader.ok()) {
    std::cerr << "rir info: " << reader.status() << "\n";
    return reader.status().code() == StatusCode::kNotFound ? kExitUsage
                                                           : kExitRunFailed;
  }
  const DatasetReader& r = **reader;
  const int64_t n = r.num_frames();
  const double duration_s = n > 1 ? r.timestamp_s(n - 1) - r.timestamp_s(0) : 0;
  std::printf("path:         %s\n", r.path().c_str());
  std::printf("format:       %s\n", r.format().c_str());
  std::printf("frames:       %lld\n", static_cast<long long>(n));
  std::printf("duration:     %.3f s (%.3f .. %.3f)\n", duration_s,
              r.timestamp_s(0), r.timestamp_s(n - 1));
  std::printf("depth scale:  %g PNG units per metre\n",
              r.rig().depth_png_scale);
  std::printf("cameras:      %zu\n", r.rig().cameras.size());
  for (const Camera& c : r.rig().cameras) {
    const Eigen::Vector3d& t = c.base_from_camera.translation;
    std::printf(
        "  %-10s %dx%d fx %.3f fy %.3f cx %.3f cy %.3f depth %.2f..%.2f m"
        " base_from_camera t [%.3f %.3f %.3f]\n",
        c.name.c_str(), c.width, c.height, c.fx, c.fy, c.cx, c.cy,
        c.depth_min_m, c.depth_max_m, t.x(), t.y(), t.z());
  }
  std::printf("ground truth: %s\n", r.ground_truth().ToString().c_str());
  if (!r.ground_truth().note.empty()) {
    std::printf("  note: %s\n", r.ground_truth().note.c_str());
  }
  if (r.instances()) {
    std::printf("instances:    %zu\n", r.instances()->instances.size());
    for (const auto& [id, info] : r.instances()->instances) {
      std::printf("  %5d %s%s\n", id, info.category.c_str(),
                  info.movable ? "" : " (unmovable)");
    }
  }
  return kExitOk;
}

}  // namespace rir::cli
