#pragma once
// Pairs of RGB-D views (an annotated source with labels, a target) for the
// label-transfer benchmark (annotation_bench.cc): the same pair is given to
// the lookup and to the splat, so their times compare directly.

#include <string>
#include <vector>

#include "engine/vision/labels/label_lookup.h"
#include "engine/vision/types.h"

namespace rir::annotation {

struct TransferPair {
  std::string name;  // "<scene>/<W>x<H>"
  Camera source_camera, target_camera;
  Rigid3d world_from_source, world_from_target;
  RgbdImage source, target;
  cv::Mat source_labels;  // CV_32SC1, the source's ground truth

  // Views into this pair (valid while it is neither moved nor destroyed).
  LookupView Source() const;
  LookupView Target() const;
};

// The pairs available here:
//  - "room/320x240", "room/640x480": a ray-cast room (floor, walls, table,
//    shelf, boxes; test_scene.h) seen from two poses 0.45 m and 12 degrees
//    apart, exact depth, always;
//  - "apc/640x480": the real APC scene's views 0 -> 1 (registered depth with
//    one valid pixel in four), when RIR_DATA_DIR holds it;
//  - "<folder name>-next/<W>x<H>" and "<folder name>-3rd/<W>x<H>" per rig
//    sequence in RIR_ANNOT_BENCH_SEQS (comma-separated; the simulator's
//    renders): camera 0 of frame 30 -> camera 0 of frame 31 (most pixels
//    overlap) and of frame 33 (the next frame at stride 3; in the
//    simulator's rotating scan it sees none of frame 30's surfaces, as most
//    annotated views do not see a given target), ground-truth poses and
//    labels.
// Sources that are named but cannot be read are skipped with a message in
// `errors`.
std::vector<TransferPair> TransferPairs(std::vector<std::string>* errors);

}  // namespace rir::annotation
