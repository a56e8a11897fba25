#pragma once
// Artifact records: what a writer node wrote, emitted on its ARTIFACTS side
// output (payload rir.Artifacts) so that a consumer of the files (the place
// manifest, a metric reading label maps back) takes them by a graph edge
// instead of a path string. The edge orders the work: a node reading the
// records runs after the writer finished every file they list.
//
// Kinds are stable names ("labels", "instances", "sfm", "top_view", ...):
// a node contract declares the kinds an output port may carry and the kinds
// an input port needs (PortSpec::Artifacts), and `rir validate` checks the
// wiring against them.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/packet.h"
#include "engine/runtime/status.h"

namespace rir {

struct Artifact {
  std::string kind;     // "labels", "instances", "sfm", ...: the stable key
  std::string path;     // the file or folder as written (absolute, or
                        // relative to the current directory)
  bool is_dir = false;  // a folder of files
  std::string what;     // one line: the content and its format
  std::string made_by;  // node type (and input) that produced it
  int64_t count = -1;   // images / instances / poses; -1 = not stated
};

struct ArtifactList {
  std::vector<Artifact> items;  // in the order the writer wants them listed

  // The record of `kind`, or nullptr.
  const Artifact* Find(const std::string& kind) const;
};

// The record of `kind` in `list`, or an error naming `port` and the kinds
// the list holds.
StatusOr<const Artifact*> RequireArtifact(const ArtifactList& list,
                                          const std::string& kind,
                                          const std::string& port);

}  // namespace rir

RIR_DECLARE_TYPE_KEY(rir::ArtifactList, "rir.Artifacts");
