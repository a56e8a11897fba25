#pragma once
// A tiny synthetic rig sequence for the annotator tests: known images
// (a grey gradient with a red box and a blue disc at fixed positions) and
// an instance table, written with the project's own rig sequence writer.

#include <opencv2/core.hpp>
#include <string>

#include "engine/runtime/status.h"

namespace rir::annotate::testing {

struct SyntheticSequence {
  int cameras = 2;
  int frames = 4;
  int width = 320, height = 240;  // pixels
};

// The colour image of camera `camera` at tick `tick`: a red box at
// kBoxRect shifted right by 4 px per tick, a blue disc at (240, 150).
cv::Mat SyntheticColor(int camera, int tick, int width, int height);
inline const cv::Rect kBoxRect(60, 60, 100, 80);

// Writes `seq` as a rig sequence into `dir` (cameras cam0, cam1, ...),
// with instances.yaml listing categories "box", "mug", "table".
Status WriteSyntheticSequence(const std::string& dir,
                              const SyntheticSequence& seq = {});

}  // namespace rir::annotate::testing
