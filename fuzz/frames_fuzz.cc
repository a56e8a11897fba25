// frames.txt of a rig sequence (ParseFramesTxt, engine/vision/io/
// trajectory_io.h): accepted ticks and timestamps increase strictly.

#include <cmath>
#include <cstdint>
#include <string>

#include "engine/vision/io/trajectory_io.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using rir::fuzz::Require;
  auto frames = rir::ParseFramesTxt(rir::fuzz::Text(data, size), "frames.txt");
  if (!frames.ok()) {
    rir::fuzz::RequireNamesFile(frames.status().ToString(), "frames.txt:");
    return 0;
  }
  Require(frames->ticks.size() == frames->stamps_s.size(), "one stamp a tick");
  for (size_t i = 0; i < frames->ticks.size(); ++i) {
    Require(frames->ticks[i] >= 0, "ticks >= 0");
    Require(std::isfinite(frames->stamps_s[i]), "finite stamps");
    if (i > 0) {
      Require(frames->ticks[i] > frames->ticks[i - 1], "ticks increase");
      Require(frames->stamps_s[i] > frames->stamps_s[i - 1], "stamps increase");
    }
  }
  return 0;
}
