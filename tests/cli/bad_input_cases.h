#pragma once
// The cases of cli_bad_inputs_test: one broken input each. In every string
// '@' stands for the case's own folder (which holds `seq/`, a good 3-frame
// rig sequence, when `needs_sequence`).

#include <string>
#include <vector>

namespace rir::cli_test {

// One change to the case's folder, made before the command runs.
struct FileEdit {
  enum Kind { kWrite, kRemove, kTruncateHalf, kMkdir, kSymlink };
  Kind kind = kWrite;
  std::string path;  // relative to the case folder
  std::string text;  // kWrite: the contents; kSymlink: the target
};

struct BadInputCase {
  std::string area;  // graph, dataset, rig, place, annotate, cli
  std::string name;
  bool needs_sequence = false;
  std::vector<FileEdit> edits;
  std::vector<std::string> args;            // the rir command line
  int exit_code = 2;                        // 1 run failed, 2 usage/validation
  std::vector<std::string> message;         // each must appear in stderr+stdout
  std::vector<std::string> must_not_exist;  // paths the command must not leave
};

// rig.yaml of the good sequence: one 16x12 camera.
inline const char* const kGoodRigYaml =
    "depth_png_scale: 1000\n"
    "cameras:\n"
    "  - name: cam0\n"
    "    width: 16\n"
    "    height: 12\n"
    "    fx: 14\n"
    "    fy: 14\n"
    "    cx: 7.5\n"
    "    cy: 5.5\n"
    "    depth_min_m: 0.3\n"
    "    depth_max_m: 5\n"
    "    base_from_camera:\n"
    "      translation_m: [0, 0, 1]\n"
    "      quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]\n";

std::vector<BadInputCase> AllBadInputCases();

}  // namespace rir::cli_test
