// Place files of the simulator (plugins/sim/place.h, docs/places.md):
// ParsePlace parses, fills from the catalogue, validates and generates the
// test changes.

#include <cstdint>
#include <string>

#include "fuzz/fuzz_util.h"
#include "plugins/sim/place.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto place = rir::sim::ParsePlace(rir::fuzz::Text(data, size), "place.yaml");
  if (!place.ok()) {
    rir::fuzz::RequireNamesFile(place.status().ToString(), "place.yaml");
    return 0;
  }
  rir::fuzz::Require(!place->rooms.empty(), "a valid place has a room");
  (void)place->FloorAreaM2();
  return 0;
}
