#pragma once
// What `rir place info` and `rir place export` say about the place model of
// a place directory (paper §5: keyframes, background OctoMap, object
// library, dense cloud), read through the same loaders testing uses, so a
// missing, corrupt or other-version file is named here first.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/place/place_manifest.h"

namespace rir {

// Appends one line per place-model entry of `place` to `lines` (counts,
// sizes, resolution, how it was made) and "place model: ... missing" lines
// for entries a complete place has but `place` lacks. Fails with the first
// file that does not load (every entry is still tried and summarised).
Status SummarisePlaceModel(const PlaceManifestFile& place,
                           std::vector<std::string>* lines);

// Writes one PLY per object cluster and per object box of the place's
// object library into `dir` (created). Returns the number of files; fails
// naming the file when the library does not load or `dir` cannot be
// written.
StatusOr<int64_t> ExportPlaceModel(const PlaceManifestFile& place,
                                   const std::string& dir);

// The entry names of the place model, in place.yaml order.
const std::vector<std::string>& PlaceModelEntries();

}  // namespace rir
