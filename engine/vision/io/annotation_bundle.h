#pragma once
// The manifest of an annotation task bundle (docs/annotator.md): what
// `rir annotate export` writes for training views and the testing phase
// writes for its annotation requests, and `rir annotate serve` serves.
//
//   {"format": "rir.annotation_bundle", "version": 1,
//    "source": "/abs/frames", "source_format": "rig_sequence",
//    "selection": "...", "cameras": ["cam0", ...], "categories": [...],
//    "tasks": [{"id": "cam0_000012", "camera": "cam0", "tick": 12,
//               "width": 640, "height": 480,
//               "image": "tasks/cam0_000012.png",
//               "annotation": "tasks/cam0_000012.json"}, ...]}

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

struct AnnotationTask {
  std::string id;  // "<camera>_<NNNNNN>": [A-Za-z0-9_.-] only
  std::string camera;
  int64_t tick = 0;
  int width = 0, height = 0;  // pixels
  std::string image;          // relative to the bundle
  std::string annotation;     // relative to the bundle
};

struct AnnotationBundle {
  std::string dir;  // absolute (not written)
  std::string source, source_format, selection;
  std::vector<std::string> cameras;
  std::vector<std::string> categories;
  std::vector<AnnotationTask> tasks;
};

// The label of a request's pre-filled outline (the testing phase's
// annotation requests): a polygon still carrying it is not an answer.
inline constexpr const char* kUnansweredLabel = "unknown";

inline constexpr const char* kAnnotationBundleFormat = "rir.annotation_bundle";
inline constexpr int kAnnotationBundleVersion = 1;

// "<camera>_<tick as 6 digits>".
std::string AnnotationTaskId(const std::string& camera, int64_t tick);
// A task of `camera` at `tick` with the bundle's file layout.
AnnotationTask MakeAnnotationTask(const std::string& camera, int64_t tick,
                                  int width, int height);
// tasks.json's text.
std::string FormatAnnotationBundle(const AnnotationBundle& bundle);

// Reads and checks DIR/tasks.json: format and version, unique ids of the
// allowed characters, relative paths inside the bundle. Errors name
// tasks.json and the task index.
StatusOr<AnnotationBundle> ReadAnnotationBundle(const std::string& dir);

// Task ids: 1..128 of [A-Za-z0-9_.-], no "..". They name files.
bool IsValidAnnotationTaskId(const std::string& id);

}  // namespace rir
