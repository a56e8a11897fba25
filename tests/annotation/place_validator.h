#pragma once
// A checker of place directories (design §6) that does not use rir: it reads
// the files with yaml-cpp, nlohmann-json and OpenCV only, so it judges what
// training wrote by the documented formats, not by rir's own readers.
//
//   std::vector<std::string> problems = ValidatePlaceDirectory(dir);
//   // empty: the place is complete and consistent
//
// What it checks:
//  - place.yaml: format rir.place, format_version 2, entries with name,
//    path (relative, inside the place), kind file|dir matching the disk,
//    what; every entry named in `required` present; `sequence`, when
//    given, an existing folder;
//  - the rig entry (calibrated_rig.yaml): cameras with name, width, height, fx, fy, cx, cy;
//  - trajectory.txt: TUM lines of 8 numbers with a unit quaternion, as many
//    as the entry's count;
//  - annotations/<camera>/NNNNNN.json: LabelMe with the camera's image
//    size, shapes with a label and >= 3 points inside the image; count;
//  - instances.yaml: unique ids >= 1 with a category;
//  - labels/<camera>/NNNNNN.png: 16-bit one channel, the camera's size, every
//    id in instances.yaml; count; at least one labelled pixel overall;
//  - local_to_global.yaml: global ids in instances.yaml;
//  - sfm: trajectory.txt, rig.yaml, cloud.ply, report.json present;
//  - top_view: a readable image;
//  - the place model: background (OctoMap's .bt header),
//    background_labels (longer than a header), cloud (binary little-endian
//    PLY whose vertex count is the entry's count), keyframes (a rig
//    sequence with keyframes.yaml and instances.yaml), objects
//    (library.yaml of format rir.object_library and clusters.bin).
// Each problem names the file and what is wrong.

#include <string>
#include <vector>

namespace rir::testing {

struct PlaceCheckOptions {
  // Entries place.yaml must list.
  std::vector<std::string> required = {
      "rig",       "trajectory", "selection",      "annotations",
      "instances", "labels",     "local_to_global"};
};

std::vector<std::string> ValidatePlaceDirectory(
    const std::string& dir, const PlaceCheckOptions& options = {});

}  // namespace rir::testing
