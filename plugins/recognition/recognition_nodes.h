#pragma once
// The recognition plugin's payloads and node registration (paper §5).
//
//   FRAMES ─► recognition/ExtractFeatures (parallel) ─► FEATURED
//          ─► recognition/Localize (serial) ─► LOCALIZED
//          ─► recognition/LabelFrames (parallel) ─► LABELLED
//          ─► recognition/ConservativePropagation (parallel) ─► RESULTS
//          ─► recognition/WriteTestRun (collector) ─► ARTIFACTS
//
// Localize holds the spatial continuity (each frame starts from the
// previous frame's refined pose), so it is serial; extracting a frame's
// features, labelling and propagating it need nothing of the others and
// run on every core.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/vision/types.h"
#include "plugins/recognition/pipeline/conservative_propagation.h"
#include "plugins/recognition/pipeline/label_frame.h"
#include "plugins/recognition/pipeline/localize.h"
#include "plugins/recognition/pipeline/test_place.h"
#include "plugins/recognition/pipeline/unexplained_regions.h"

namespace rir::recognition {

// One test frame with its features (ExtractFeatures).
struct FeaturedFrame {
  RigFrame frame;                        // depth with one-pixel holes filled
  std::vector<LiftedFeatures> features;  // per camera
  double features_s = 0;                 // stage time (wall)
};

// One test frame after localisation.
struct LocalizedFrame {
  RigFrame frame;  // the images (shared cv::Mat data) and ground truth
  std::vector<LiftedFeatures> features;  // per camera
  Rigid3d predicted;                     // the pose localisation started from
  LocalizeResult localization;
  double features_s = 0, localize_s = 0;  // stage times (wall)
};

// One test frame after LabelFrames: the votes' decision, before
// conservative propagation.
struct LabelledFrame {
  LocalizedFrame localized;
  FrameLabelling labelling;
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
  // Of the votes' decision (before propagation).
  int64_t background_pixels = 0, stayed_pixels = 0, object_pixels = 0,
          unlabelled_pixels = 0;
  PropagationStats propagation;         // summed over the cameras
  int64_t final_unlabelled_pixels = 0;  // valid depth, no label, at the end
  // Large unexplained regions (unexplained_regions.h), all cameras; a
  // frame with any is an annotation request. `request_color` holds, per
  // camera with a region, its colour image (shared pixels), else empty.
  std::vector<UnexplainedRegion> regions;
  std::vector<cv::Mat> request_color;
  double features_s = 0, localize_s = 0, warp_s = 0, objects_s = 0,
         propagate_s = 0;
  // steady_clock time (s) at which propagation finished the frame: the
  // intervals between frames are the pipeline's rate, the stage times
  // above its latency (stages of different frames overlap).
  double done_s = 0;
};

// The place of `dir`, loaded once per process and shared by the nodes of a
// run (a handful of keyframes and the object library). A given
// `keyframe_cache_mb` bounds the decoded keyframe images: the load's when
// this call loads the place, from now on when it is already loaded.
StatusOr<std::shared_ptr<const TestPlace>> SharedTestPlace(
    const std::string& dir,
    std::optional<double> keyframe_cache_mb = std::nullopt);

// The place's background model (place.yaml entries background and
// background_labels) with its renderer, loaded once per process like the
// place.
struct PlaceBackground {
  BackgroundModel model;
  std::unique_ptr<BackgroundRenderer> renderer;  // renders `model`
};
StatusOr<std::shared_ptr<const PlaceBackground>> SharedPlaceBackground(
    const std::string& dir);

Status RegisterExtractFeatures(NodeRegistry& registry);  // features_node.cc
Status RegisterLocalize(NodeRegistry& registry);         // localize_node.cc
Status RegisterLabelFrames(NodeRegistry& registry);      // label_frames_node.cc
Status RegisterConservativePropagation(
    NodeRegistry& registry);                          // propagate_node.cc
Status RegisterWriteTestRun(NodeRegistry& registry);  // write_test_run.cc

}  // namespace rir::recognition

RIR_DECLARE_TYPE_KEY(rir::recognition::FeaturedFrame,
                     "rir.recognition.FeaturedFrame");
RIR_DECLARE_TYPE_KEY(rir::recognition::LocalizedFrame,
                     "rir.recognition.LocalizedFrame");
RIR_DECLARE_TYPE_KEY(rir::recognition::LabelledFrame,
                     "rir.recognition.LabelledFrame");
RIR_DECLARE_TYPE_KEY(rir::recognition::TestFrameResult,
                     "rir.recognition.TestFrameResult");
