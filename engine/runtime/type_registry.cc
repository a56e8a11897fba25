#include "engine/runtime/type_registry.h"

#include <utility>

namespace rir {

namespace {

// Human names of the std.* keys declared in packet.h; registered in Global()
// so that node contracts using them pass NodeRegistry's type-key check.
void RegisterStandardTypes(TypeRegistry* registry) {
  const std::pair<const char*, const char*> kStandard[] = {
      {TypeKey<bool>(), "boolean"},
      {TypeKey<int64_t>(), "64-bit integer"},
      {TypeKey<double>(), "floating-point number"},
      {TypeKey<std::string>(), "text"},
      {TypeKey<std::vector<double>>(), "list of numbers"},
      {TypeKey<std::vector<std::string>>(), "list of strings"},
  };
  for (const auto& [key, name] : kStandard) {
    TypeInfo info;
    info.key = key;
    info.human_name = name;
    // Cannot fail: the registry is new and the keys are distinct.
    (void)registry->Register(std::move(info));
  }
}

}  // namespace

TypeRegistry& TypeRegistry::Global() {
  static TypeRegistry* registry = [] {
    auto* r = new TypeRegistry();
    RegisterStandardTypes(r);
    return r;
  }();
  return *registry;
}

Status TypeRegistry::Register(TypeInfo info) {
  if (info.key.empty()) {
    return InvalidArgumentError(
        "cannot register a payload type with an "
        "empty key (human name '" +
        info.human_name + "')");
  }
  if (info.key == "*") {
    return InvalidArgumentError(
        "\"*\" is reserved for ports that accept any type");
  }
  std::lock_guard<std::mutex> lock(mu_);
  auto it = types_.find(info.key);
  if (it != types_.end()) {
    if (it->second.human_name != info.human_name) {
      return AlreadyExistsError(
          "payload type " + info.key + " is already registered as '" +
          it->second.human_name + "'; cannot register it again as '" +
          info.human_name + "'");
    }
    // Same type from another plugin: keep the first, but fill in save/load
    // functions the first registration did not have.
    if (!it->second.save) it->second.save = std::move(info.save);
    if (!it->second.load) it->second.load = std::move(info.load);
    return Status::Ok();
  }
  std::string key = info.key;
  types_.emplace(std::move(key), std::move(info));
  return Status::Ok();
}

const TypeInfo* TypeRegistry::Find(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = types_.find(key);
  // std::map nodes are stable and entries are never removed, so the pointer
  // stays valid after the lock is released.
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> TypeRegistry::Keys() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> keys;
  keys.reserve(types_.size());
  for (const auto& [key, info] : types_) keys.push_back(key);
  return keys;
}

std::string TypeRegistry::Describe(const std::string& key) const {
  if (key == "*") return "* (any type)";
  const TypeInfo* info = Find(key);
  if (info == nullptr || info->human_name.empty()) return key;
  return key + " (" + info->human_name + ")";
}

Status TypeRegistry::Save(const Packet& packet, const std::string& path) const {
  if (packet.IsEmpty()) {
    return FailedPreconditionError("cannot save an empty packet to " + path);
  }
  const TypeInfo* info = Find(packet.type_key());
  if (info == nullptr) {
    return NotFoundError("cannot save " + packet.type_key() + " to " + path +
                         ": the payload type is not registered");
  }
  if (!info->save) {
    return UnimplementedError("cannot save " + Describe(packet.type_key()) +
                              " to " + path + ": the type has no saver");
  }
  return info->save(packet, path)
      .WithContext("saving " + packet.type_key() + " to " + path);
}

StatusOr<Packet> TypeRegistry::Load(const std::string& key,
                                    const std::string& path) const {
  const TypeInfo* info = Find(key);
  if (info == nullptr) {
    return NotFoundError("cannot load " + key + " from " + path +
                         ": the payload type is not registered");
  }
  if (!info->load) {
    return UnimplementedError("cannot load " + Describe(key) + " from " + path +
                              ": the type has no loader");
  }
  StatusOr<Packet> packet = info->load(path);
  if (!packet.ok()) {
    return packet.status().WithContext("loading " + key + " from " + path);
  }
  if (packet->type_key() != key) {
    return InternalError("loader of " + key + " returned a packet of type " +
                         packet->type_key() + " for " + path);
  }
  return packet;
}

}  // namespace rir
