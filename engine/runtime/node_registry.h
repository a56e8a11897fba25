#pragma once
// NodeRegistry: node type name -> contract and factory. Owned by the host;
// plugin libraries add their types from their registration function (no
// static self-registration objects).

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/runtime/type_registry.h"

namespace rir {

struct NodeTypeEntry {
  NodeContract contract;
  NodeFactory factory;
  std::string library;  // plugin library path, or "" for built-in types
};

class NodeRegistry {
 public:
  // The process-wide registry.
  static NodeRegistry& Global();

  // Registers a node class with a static Contract(). kAlreadyExists when the
  // type name is taken (the message names both libraries); kInvalidArgument
  // when the contract fails its Check() or uses an unregistered type key.
  template <typename T>
  Status Register() {
    return Register(T::Contract(), [] { return std::make_unique<T>(); });
  }
  Status Register(NodeContract contract, NodeFactory factory);

  // nullptr when unknown.
  const NodeTypeEntry* Find(const std::string& type) const;
  std::vector<std::string> TypeNames() const;  // sorted
  // The registered name closest to `type` (case-insensitive edit distance),
  // or "" when none is within max(2, type.size() / 3) edits.
  std::string ClosestName(const std::string& type) const;

  StatusOr<std::unique_ptr<Node>> Create(const std::string& type) const;

  // The library whose registration function is running; recorded in entries.
  void SetCurrentLibrary(std::string library);
  // The type registry plugins register payload types with.
  TypeRegistry& types() { return TypeRegistry::Global(); }

 private:
  mutable std::mutex mu_;
  std::map<std::string, NodeTypeEntry> entries_;
  std::string current_library_;
};

}  // namespace rir
