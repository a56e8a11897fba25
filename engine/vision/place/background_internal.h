#pragma once
// Internals of the background model shared by its .cc files
// (background_model.cc, background_io.cc, background_render.cc). Includes
// octomap: never include this from a public header.

#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/vision/place/background_model.h"

namespace rir {

inline uint64_t PackKey(const octomap::OcTreeKey& k) {
  return static_cast<uint64_t>(k[0]) | (static_cast<uint64_t>(k[1]) << 16) |
         (static_cast<uint64_t>(k[2]) << 32);
}

struct BackgroundModel::Impl {
  explicit Impl(double resolution_m) : tree(resolution_m) {}
  octomap::OcTree tree;
  std::vector<std::string> categories{""};
  std::vector<BackgroundLeaf> leaves;            // sorted by key
  std::unordered_map<uint64_t, uint32_t> index;  // PackKey -> leaves[i]
  std::string made_by;

  void BuildIndex() {
    index.clear();
    index.reserve(leaves.size());
    for (size_t i = 0; i < leaves.size(); ++i) {
      const BackgroundLeaf& l = leaves[i];
      index[static_cast<uint64_t>(l.key[0]) |
            (static_cast<uint64_t>(l.key[1]) << 16) |
            (static_cast<uint64_t>(l.key[2]) << 32)] = static_cast<uint32_t>(i);
    }
  }
  const BackgroundLeaf* Find(const octomap::OcTreeKey& k) const {
    auto it = index.find(PackKey(k));
    return it == index.end() ? nullptr : &leaves[it->second];
  }
};

// Offsets from the voxel centre quantised to 1/127 of half an edge, normals
// to 1/127 per component: what the label file stores (int8 each).
Eigen::Vector3f QuantiseOffset(const Eigen::Vector3f& offset, float half);
Eigen::Vector3f QuantiseNormal(const Eigen::Vector3f& n);
// The normal of every leaf from its 3x3x3 neighbourhood's surface points.
void EstimateNormals(BackgroundModel::Impl* model);

}  // namespace rir
