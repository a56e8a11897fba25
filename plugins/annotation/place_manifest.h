#pragma once
// place.yaml, the manifest of a place directory (design §6): format version,
// what each file is, how it was made. Testing reads a place through it.
//
//   format: rir.place
//   format_version: 1
//   made_by: "graphs/train.yaml: SfM poses, simulated annotator"
//   sequence: /data/kitchen/train    # the training frames (optional); what
//                                    # `rir annotate export PLACE` reads
//   entries:
//     - name: labels                 # stable key readers look up
//       path: labels                 # relative to the place directory
//       kind: dir                    # file | dir
//       what: "propagated label maps: labels/<camera>/NNNNNN.png, ..."
//       made_by: annotation/PropagateLabels
//       count: 576                   # optional: images, instances, ...
//
// The writer writes place.yaml last, after every file it lists, so a place
// directory with a place.yaml is complete (an interrupted run leaves none).

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace rir::annotation {

struct PlaceEntry {
  std::string name;     // "rig", "trajectory", "annotations", ...
  std::string path;     // relative to the place directory
  bool is_dir = false;  // kind: dir
  std::string what;     // one line: the content and its format
  std::string made_by;  // node type (and input) that produced it
  int64_t count = -1;   // images / instances / poses; -1 = not stated
};

// Writes DIR/place.yaml atomically. `made_by` says how the place was made
// (graph, poses, annotator); `sequence` ("" = none) is the training
// sequence folder, written as an absolute path.
Status WritePlaceManifest(const std::string& dir, const std::string& made_by,
                          const std::string& sequence,
                          const std::vector<PlaceEntry>& entries);

}  // namespace rir::annotation
