#include "engine/runtime/node_registry.h"

#include <utility>

#include "engine/runtime/closest_name.h"

namespace rir {

NodeRegistry& NodeRegistry::Global() {
  static NodeRegistry* registry = new NodeRegistry();
  return *registry;
}

namespace {
std::string LibraryName(const std::string& library) {
  return library.empty() ? "the host (built-in)" : library;
}

Status CheckTypeKeys(const NodeContract& contract) {
  const TypeRegistry& types = TypeRegistry::Global();
  for (const auto* ports : {&contract.inputs, &contract.outputs}) {
    for (const PortSpec& p : *ports) {
      if (p.type_key == "*" || types.Has(p.type_key)) continue;
      return InvalidArgumentError(
          "node contract " + contract.type + ": port " + p.name +
          " uses payload type " + p.type_key +
          ", which is not registered in the TypeRegistry (register it before "
          "the node types that use it)");
    }
  }
  return Status::Ok();
}
}  // namespace

Status NodeRegistry::Register(NodeContract contract, NodeFactory factory) {
  RIR_RETURN_IF_ERROR(contract.Check());
  RIR_RETURN_IF_ERROR(CheckTypeKeys(contract));
  if (!factory) {
    return InvalidArgumentError("node type " + contract.type +
                                " registered without a factory");
  }
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(contract.type);
  if (it != entries_.end()) {
    return AlreadyExistsError(
        "node type " + contract.type + " is already registered by " +
        LibraryName(it->second.library) + "; cannot register it again from " +
        LibraryName(current_library_));
  }
  std::string type = contract.type;
  entries_.emplace(
      std::move(type),
      NodeTypeEntry{std::move(contract), std::move(factory), current_library_});
  return Status::Ok();
}

const NodeTypeEntry* NodeRegistry::Find(const std::string& type) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(type);
  // Entries are never removed and std::map nodes are stable.
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<std::string> NodeRegistry::TypeNames() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> names;
  names.reserve(entries_.size());
  for (const auto& [name, entry] : entries_) names.push_back(name);
  return names;  // std::map keeps them sorted
}

std::string NodeRegistry::ClosestName(const std::string& type) const {
  return rir::ClosestName(type, TypeNames());
}

StatusOr<std::unique_ptr<Node>> NodeRegistry::Create(
    const std::string& type) const {
  const NodeTypeEntry* entry = Find(type);
  if (entry == nullptr) {
    std::string message = "unknown node type " + type;
    const std::string closest = ClosestName(type);
    if (!closest.empty()) message += "; did you mean " + closest + "?";
    return NotFoundError(message);
  }
  std::unique_ptr<Node> node = entry->factory();
  if (node == nullptr) {
    return InternalError("the factory of node type " + type +
                         " returned no node");
  }
  return node;
}

void NodeRegistry::SetCurrentLibrary(std::string library) {
  std::lock_guard<std::mutex> lock(mu_);
  current_library_ = std::move(library);
}

}  // namespace rir
