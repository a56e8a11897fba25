#pragma once
// Writes what `rir sim` leaves in its output folder:
//   a rig sequence (design §5) through RigSequenceWriter: rig.yaml
//   (nominal), rig_groundtruth.yaml (true), frames.txt, colour, depth,
//   groundtruth.txt (true world_from_base), labels/, instances.yaml (with
//   test status); plus place_mesh.ply (the ground-truth mesh of this phase,
//   coloured by instance, with a per-face instance id) and top_view.png
//   (floor plan, objects, path), objects.yaml (every object's ground-truth
//   world_from_object in this phase, FormatObjectPoses). Same simulator
//   options -> identical bytes.

#include <functional>
#include <string>

#include "engine/runtime/status.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {

struct OutputOptions {
  bool overwrite = false;
  // Frames rendered in parallel on a pool while the calling thread writes
  // them in order; files do not depend on it.
  int threads = 1;
  // Called after every written frame with (written, total).
  std::function<void(int64_t, int64_t)> progress;
};

Status WriteSimulation(const Simulator& sim, const std::string& out_dir,
                       const OutputOptions& options);

// The mesh as binary little-endian PLY (vertex x y z red green blue, face
// vertex_indices + instance).
std::string FormatPly(const Scene& scene);
// objects.yaml: format rir.sim_objects version 1, phase, and per object
// {id, name, status, t: [x, y, z], q_xyzw: [...]}, world_from_object in
// the ground-truth world (the object's own frame: its footprint centre on
// the floor or support, x along its length).
std::string FormatObjectPoses(const Scene& scene);
// 8-bit BGR top view at `px_per_m`.
cv::Mat DrawTopView(const Simulator& sim, double px_per_m = 100);

}  // namespace rir::sim
