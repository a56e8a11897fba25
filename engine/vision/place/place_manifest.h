#pragma once
// place.yaml, the manifest of a place directory (design §6): format version,
// what each file is, how it was made. Testing reads a place through it.
//
//   format: rir.place
//   format_version: 2                # 1: a place without the §5 model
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
// annotation/PlaceManifest writes place.yaml from the artifact records of
// the writers (engine/vision/io/artifacts.h); its inputs are edges from
// them, so it runs last, after every file it lists, and a place directory
// with a place.yaml is complete: the writers that change listed files
// (annotation/PropagateLabels, annotation/WriteResults) remove the old
// place.yaml first, so an interrupted rerun leaves none.
//
// Rerunning into the same folder: every writer owns the files of its own
// kind and name in its sub-folders (labels/<camera>/NNNNNN.png,
// annotations/<camera>/NNNNNN.json, <camera> a camera of the rig) and removes
// those it did not write in this run, so the folder holds exactly what
// place.yaml lists. Any other file (another name, extension or folder) is
// never removed.

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

struct PlaceEntry {
  std::string name;     // "rig", "trajectory", "annotations", ...
  std::string path;     // relative to the place directory
  bool is_dir = false;  // kind: dir
  std::string what;     // one line: the content and its format
  std::string made_by;  // node type (and input) that produced it
  int64_t count = -1;   // images / instances / poses; -1 = not stated
};

// The `what` lines of the label maps and the instance table, shared by
// their writers.
extern const char* const kLabelsWhat;
extern const char* const kInstancesWhat;

// The training run's frame selection, which the label maps' ticks index
// (labels/<camera>/NNNNNN.png, NNNNNN = tick of the run): `count` frames,
// the first and last of them dataset frames `first` and `last`
// (FrameSequence::source_index). A reader of the place that pairs those
// maps with frames must read the sequence with the same selection (stride,
// range); count = -1 when not recorded (places written before the record).
struct PlaceFrames {
  int64_t count = -1, first = -1, last = -1;
  bool recorded() const { return count >= 0; }
};

// Writes DIR/place.yaml atomically. `made_by` says how the place was made
// (graph, poses, annotator); `sequence` ("" = none) is the training
// sequence folder, written as an absolute path; `frames` (written when
// recorded) its selection.
Status WritePlaceManifest(const std::string& dir, const std::string& made_by,
                          const std::string& sequence,
                          const std::vector<PlaceEntry>& entries,
                          const PlaceFrames& frames = {});

// The format version WritePlaceManifest writes. Version 1 places (the
// training outputs without keyframes, background and object library) are
// read too: graphs/build_place_model.yaml completes them.
inline constexpr int kPlaceFormatVersion = 2;

// place.yaml as read back.
struct PlaceManifestFile {
  std::string dir;  // the place directory as given
  int format_version = 0;
  std::string made_by;
  std::string sequence;  // "" when not recorded
  PlaceFrames frames;    // the training run's selection of `sequence`
  std::vector<PlaceEntry> entries;

  // The entry called `name`, or nullptr.
  const PlaceEntry* Find(const std::string& name) const;
  // DIR/<path of entry `name`>, or an error naming place.yaml and the
  // missing entry (`hint` says which graph makes it), or the listed path
  // when it does not exist (file or folder as the entry's kind says).
  StatusOr<std::string> Require(const std::string& name,
                                const std::string& hint = "") const;
};

// Reads DIR/place.yaml. Fails naming the file (and line) when it is
// missing, not YAML, not `format: rir.place`, of a format version other than
// 1..kPlaceFormatVersion, or an entry lacks name/path/kind, repeats a name,
// or has a path outside DIR.
StatusOr<PlaceManifestFile> ReadPlaceManifest(const std::string& dir);

// Removes DIR/place.yaml if there is one: the caller is about to change
// files it lists. Fails naming the file when it cannot be removed.
Status RemovePlaceManifest(const std::string& dir);

// Removes the files FOLDER/<camera>/NNNNNN<ext> (six digits; `ext` with its
// dot) of `cameras` whose lexically normal path is not in `written`: a
// writer's files of an earlier run. Files of other names are left alone.
// Returns how many it removed; fails naming a file it cannot remove.
StatusOr<int64_t> RemoveStaleNumbered(const std::string& folder,
                                      const std::vector<std::string>& cameras,
                                      const std::string& ext,
                                      const std::set<std::string>& written);

// True for "000012.png" with ext ".png": six digits and `ext`.
bool IsNumberedFileName(const std::string& name, const std::string& ext);

// The lexically normal form of `path`, as RemoveStaleNumbered compares.
std::string NormalPath(const std::string& path);

// A rig sequence (frames.txt or rig.yaml in DIR) keeps ground truth in the
// same labels/<camera>/NNNNNN.png layout: writing a place there would
// destroy it. Fails naming `param` and the file that marks it.
Status RefuseRigSequence(const std::string& dir, const std::string& param);

}  // namespace rir
