#pragma once
// The recognition plugin's payloads and node registration (paper §5).
//
//   FRAMES ─► recognition/Localize (serial) ─► LOCALIZED
//          ─► recognition/LabelFrames (parallel) ─► RESULTS
//          ─► recognition/WriteTestRun (collector) ─► ARTIFACTS
//
// Localize holds the spatial continuity (each frame starts from the
// previous frame's refined pose), so it is serial; labelling a localised
// frame needs nothing of the others and runs on every core.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/vision/types.h"
#include "plugins/recognition/pipeline/label_frame.h"
#include "plugins/recognition/pipeline/localize.h"
#include "plugins/recognition/pipeline/test_place.h"

namespace rir::recognition {

// One test frame after localisation.
struct LocalizedFrame {
  RigFrame frame;  // the images (shared cv::Mat data) and ground truth
  std::vector<LiftedFeatures> features;  // per camera
  Rigid3d predicted;                     // the pose localisation started from
  LocalizeResult localization;
  double features_s = 0, localize_s = 0;  // stage times (wall)
};

// One labelled test frame; the label maps as the 16-bit PNG bytes
// WriteTestRun writes (EncodeLabelPng, on LabelFrames' worker threads), so
// a whole sequence's results stay small.
struct TestFrameResult {
  int64_t tick = 0;
  double timestamp_s = 0;
  Rigid3d predicted;
  LocalizeResult localization;
  std::optional<Rigid3d> truth_world_from_camera0;  // ground truth
  std::vector<std::string> label_png;               // per camera
  std::vector<RecognizedObject> objects;
  int64_t background_pixels = 0, stayed_pixels = 0, object_pixels = 0,
          unlabelled_pixels = 0;
  double features_s = 0, localize_s = 0, warp_s = 0, objects_s = 0;
};

// The place of `dir`, loaded once per process and shared by the nodes of a
// run (a handful of keyframes and the object library).
StatusOr<std::shared_ptr<const TestPlace>> SharedTestPlace(
    const std::string& dir);

Status RegisterLocalize(NodeRegistry& registry);      // localize_node.cc
Status RegisterLabelFrames(NodeRegistry& registry);   // label_frames_node.cc
Status RegisterWriteTestRun(NodeRegistry& registry);  // write_test_run.cc

}  // namespace rir::recognition

RIR_DECLARE_TYPE_KEY(rir::recognition::LocalizedFrame,
                     "rir.recognition.LocalizedFrame");
RIR_DECLARE_TYPE_KEY(rir::recognition::TestFrameResult,
                     "rir.recognition.TestFrameResult");
