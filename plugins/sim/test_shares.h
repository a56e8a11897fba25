#pragma once
// What a test phase asks of a recogniser: the labelled test pixels by kind
// (docs/places.md, "Harder test phases"; `rir sim PLACE --phase test
// --shares`).
//
// Every frame of the test phase (options' stride, rig size, seed and sensor)
// is rendered twice with the same sensor noise: under the test phase's light
// and under the training phase's light (the test geometry both times). Each
// pixel with valid depth and a label is one of: static unmovable, static
// movable (instances of status static), moved, new; a static pixel whose
// colour differs between the two renders by more than `max_color_diff`
// (mean absolute BGR, the baselines' colour test) is relit instead.

#include <cstdint>
#include <string>

#include "engine/runtime/status.h"
#include "plugins/sim/place.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {

struct PixelShares {
  int64_t static_unmovable = 0, static_movable = 0, moved = 0, added = 0,
          relit = 0;
  int64_t frames = 0;
  int64_t total() const {
    return static_unmovable + static_movable + moved + added + relit;
  }
};

// `options.phase` is ignored (always the test phase). Errors name the frame.
StatusOr<PixelShares> MeasureTestShares(const Place& place, SimOptions options,
                                        double max_color_diff);

// "| LABEL | su | sm | moved | new | relit | N frames, P px |", percent.
std::string SharesRow(const std::string& label, const PixelShares& shares);

}  // namespace rir::sim
