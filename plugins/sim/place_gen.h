#pragma once
// Seeded generation of test-phase changes for the big places.
//
// A place file may ask for changes instead of listing each one:
//
//   test_changes:
//     generate: {seed: 7, moved_fraction: 0.2, removed_fraction: 0.05,
//                new_fraction: 0.06}
//     moved: [...]     # hand-written changes still come first and count
//     removed: [...]   # towards the fractions
//     new: [...]
//
// The generator tops up the listed changes until
//   moved   = round(moved_fraction   * movable objects),
//   removed = round(removed_fraction * movable objects),
//   new     = round(new_fraction     * objects).
// It only touches movable objects that carry nothing in either phase, and
// moves them the way people do: things on a support go to a free spot on a
// support of the same kind (mug from one desk to another, book to another
// shelf board), things on the floor (chairs, bins, bags) shift by 0.15-0.6 m
// and turn by up to 40°, heavy furniture (sofas, tables, desks, coffee
// tables) by 0.15-0.3 m and 10°. New objects are small models with textures that
// no training object has (seeds and colours drawn here), put on free
// support tops or free floor. Every change is kept only when the object
// lies inside a room and overlaps nothing in the test phase, so the result
// passes ValidatePlace. Same place file -> same changes on every platform
// (own integer RNG mapping, no std:: distributions).

#include <cstdint>
#include <vector>

#include "engine/runtime/status.h"
#include "plugins/sim/place.h"
#include "plugins/sim/scene.h"

namespace rir::sim {

// Adds the generated changes to place->test (no-op without `generate`).
// Fails, naming the file and line of `generate`, when the fractions cannot
// be met (no free spot found after many tries).
Status GenerateTestChanges(Place* place);

// Checks object `index` of a phase layout: every corner of every part lies
// in some room (below its ceiling) and no part overlaps a part of another
// object by more than 5 mm. The message names the object's line.
Status CheckObjectFits(const Place& place, Phase phase,
                       const std::vector<PlacedObject>& objects, size_t index);

}  // namespace rir::sim
