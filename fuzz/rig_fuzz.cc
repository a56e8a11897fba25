// rig.yaml (engine/vision/io/rig_io.h) and its sibling instances.yaml
// (engine/vision/io/instance_io.h): an accepted rig passes CheckRig and reads
// back the same after FormatRigYaml.

#include <cstdint>
#include <string>

#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/rig_io.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using rir::fuzz::Require;
  const std::string text = rir::fuzz::Text(data, size);
  auto rig = rir::ParseRigYaml(text, "rig.yaml");
  if (!rig.ok()) {
    rir::fuzz::RequireNamesFile(rig.status().ToString(), "rig.yaml");
  } else {
    Require(rir::CheckRig(*rig).ok(), "an accepted rig passes CheckRig");
    auto again = rir::ParseRigYaml(rir::FormatRigYaml(*rig), "again.yaml");
    Require(again.ok(), "a written rig reads back");
    Require(again->cameras.size() == rig->cameras.size(),
            "a written rig reads back the same cameras");
  }
  auto table = rir::ParseInstanceTable(text, "instances.yaml");
  if (!table.ok()) {
    rir::fuzz::RequireNamesFile(table.status().ToString(), "instances.yaml");
  } else {
    auto again =
        rir::ParseInstanceTable(rir::FormatInstanceTable(*table), "again.yaml");
    Require(again.ok(), "a written instance table reads back");
  }
  return 0;
}
