#pragma once
// Annotation task bundles: the self-contained folder that
// `rir annotate export` writes and `rir annotate serve` serves. It can be
// zipped and uploaded to a crowd-sourcing platform as is, and LabelMe
// (the desktop tool) opens its tasks/ folder directly.
//
//   BUNDLE/
//     tasks.json                 the manifest (below)
//     categories.txt             the place's category list, one per line
//     tasks/<camera>_<NNNNNN>.png   colour image of one task (camera, tick)
//     tasks/<camera>_<NNNNNN>.json  its LabelMe JSON: empty until annotated;
//                                   "imagePath" is the PNG beside it
//
// tasks.json:
//   {"format": "rir.annotation_bundle", "version": 1,
//    "source": "/abs/place", "source_format": "rig_sequence",
//    "selection": "selected_views.txt" | "--frames" | "--stride 10",
//    "cameras": ["cam0", ...], "categories": ["mug", ...],
//    "tasks": [{"id": "cam0_000012", "camera": "cam0", "tick": 12,
//               "width": 640, "height": 480,
//               "image": "tasks/cam0_000012.png",
//               "annotation": "tasks/cam0_000012.json"}, ...]}
// Ticks are the reader's ticks of the source (frame i of OpenDataset with
// default options has tick i; for rig sequences that is the tick of
// frames.txt). Paths in the manifest are relative to the bundle, never
// absolute and never contain "..".

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/annotation_bundle.h"

namespace rir::annotate {

using Task = AnnotationTask;
using Bundle = AnnotationBundle;

// One image chosen for annotation.
struct View {
  std::string camera;
  int64_t tick = 0;
};

struct ExportOptions {
  std::string place;  // a dataset folder, or a place dir (ResolvePlace)
  std::string out;    // bundle folder; empty = <place>/annotation_bundle
  // Which images become tasks, first match wins:
  //  1. `frames` ("cam0:12,cam1:40") when non-empty;
  //  2. every `stride`-th tick (all cameras) when stride > 0;
  //  3. <place>/selected_views.txt, selected_views.yaml or selection.yaml
  //     (what annotation/WriteResults writes) when present;
  //  4. every kDefaultStride-th tick, all cameras.
  std::string frames;
  int64_t stride = 0;
  // Category list: a file (one per line) or a comma-separated list; empty =
  // <place>/categories.txt, else the categories of the source's instance
  // table (instances.yaml), else none (annotators type their own).
  std::string categories;
  // Replace the images and manifest of an existing bundle. Annotation JSON
  // files that already exist are kept either way: human work is never
  // thrown away by an export.
  bool overwrite = false;
};

inline constexpr int64_t kDefaultStride = 10;

// Where the frames of `place` are: the folder itself when OpenDataset
// recognises it, else "sequence:"/"training_sequence:" of its place.yaml,
// else the first of train/, training/, sequence/, frames/ that is a dataset.
StatusOr<std::string> ResolvePlace(const std::string& place);

// Parses a selection file: one view per line as "cam0 12", "cam0:12" or
// "cam0/000012" (text), or YAML `views: [{camera: cam0, tick: 12}, ...]`
// or `images: [{image: cam0/000012, ...}, ...]` (annotation/WriteResults'
// selection.yaml; a camera may also be given by its rig index).
// '#' starts a comment. Errors name the file and line.
StatusOr<std::vector<View>> ParseSelectedViews(const std::string& text,
                                               const std::string& source);
// "cam0:12,cam1:40" (the --frames option).
StatusOr<std::vector<View>> ParseFramesOption(const std::string& text);

// Writes the bundle; returns it as it will be read back.
StatusOr<Bundle> ExportBundle(const ExportOptions& options);

// Reads and checks tasks.json of `dir`: format and version, unique ids of
// the allowed characters, relative paths inside the bundle. Errors name
// tasks.json and the task index.
StatusOr<Bundle> ReadBundle(const std::string& dir);

// Task ids: 1..128 of [A-Za-z0-9_.-], no "..". They name files.
bool IsValidTaskId(const std::string& id);

// The empty LabelMe document of a task (what export writes).
std::string EmptyLabelMe(const Task& task);

}  // namespace rir::annotate
