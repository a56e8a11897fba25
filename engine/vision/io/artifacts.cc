#include "engine/vision/io/artifacts.h"

namespace rir {

const Artifact* ArtifactList::Find(const std::string& kind) const {
  for (const Artifact& a : items) {
    if (a.kind == kind) return &a;
  }
  return nullptr;
}

StatusOr<const Artifact*> RequireArtifact(const ArtifactList& list,
                                          const std::string& kind,
                                          const std::string& port) {
  if (const Artifact* a = list.Find(kind)) return a;
  std::string kinds;
  for (const Artifact& a : list.items)
    kinds += (kinds.empty() ? "" : ", ") + a.kind;
  return InvalidArgumentError(
      port + ": no record of kind '" + kind +
      "' (it lists: " + (kinds.empty() ? "nothing" : kinds) + ")");
}

}  // namespace rir
