#include "engine/runtime/type_registry.h"

#include <utility>

#include "engine/runtime/type_codec.h"

namespace rir {

namespace {

template <typename T, typename Enc, typename Dec>
void SetCodecOf(TypeInfo* info, Enc enc, Dec dec) {
  SetCodec<T>(info, std::function<void(const T&, ByteWriter&)>(enc),
              std::function<bool(ByteReader&, T*)>(dec));
}

// Codecs of the std.* payloads, so that any node with such side outputs
// can be cached.
void SetStandardCodec(TypeInfo* info) {
  const std::string& key = info->key;
  if (key == TypeKey<bool>()) {
    SetCodecOf<bool>(
        info, [](const bool& v, ByteWriter& w) { w.Bool(v); },
        [](ByteReader& r, bool* v) { return *v = r.Bool(), true; });
  } else if (key == TypeKey<int64_t>()) {
    SetCodecOf<int64_t>(
        info, [](const int64_t& v, ByteWriter& w) { w.I64(v); },
        [](ByteReader& r, int64_t* v) { return *v = r.I64(), true; });
  } else if (key == TypeKey<double>()) {
    SetCodecOf<double>(
        info, [](const double& v, ByteWriter& w) { w.F64(v); },
        [](ByteReader& r, double* v) { return *v = r.F64(), true; });
  } else if (key == TypeKey<std::string>()) {
    SetCodecOf<std::string>(
        info, [](const std::string& v, ByteWriter& w) { w.Str(v); },
        [](ByteReader& r, std::string* v) { return *v = r.Str(), true; });
  } else if (key == TypeKey<std::vector<double>>()) {
    SetCodecOf<std::vector<double>>(
        info,
        [](const std::vector<double>& v, ByteWriter& w) {
          w.U64(v.size());
          for (double x : v) w.F64(x);
        },
        [](ByteReader& r, std::vector<double>* v) {
          v->resize(r.Count(8));
          for (double& x : *v) x = r.F64();
          return true;
        });
  } else if (key == TypeKey<std::vector<std::string>>()) {
    SetCodecOf<std::vector<std::string>>(
        info,
        [](const std::vector<std::string>& v, ByteWriter& w) {
          w.U64(v.size());
          for (const std::string& x : v) w.Str(x);
        },
        [](ByteReader& r, std::vector<std::string>* v) {
          v->resize(r.Count(8));
          for (std::string& x : *v) x = r.Str();
          return true;
        });
  }
}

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
    SetStandardCodec(&info);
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
    if (!it->second.encode) it->second.encode = std::move(info.encode);
    if (!it->second.decode) it->second.decode = std::move(info.decode);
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

bool TypeRegistry::HasCodec(const std::string& key) const {
  const TypeInfo* info = Find(key);
  return info != nullptr && info->encode && info->decode;
}

StatusOr<std::string> TypeRegistry::Encode(const Packet& packet) const {
  if (packet.IsEmpty()) return FailedPreconditionError("empty packet");
  const TypeInfo* info = Find(packet.type_key());
  if (info == nullptr || !info->encode) {
    return UnimplementedError(Describe(packet.type_key()) +
                              " has no byte codec");
  }
  return info->encode(packet);
}

StatusOr<Packet> TypeRegistry::Decode(const std::string& key,
                                      std::string_view bytes) const {
  const TypeInfo* info = Find(key);
  if (info == nullptr || !info->decode) {
    return UnimplementedError(Describe(key) + " has no byte codec");
  }
  StatusOr<Packet> packet = info->decode(bytes);
  if (!packet.ok()) return packet.status().WithContext("decoding " + key);
  if (packet->type_key() != key) {
    return InternalError("decoder of " + key + " returned a packet of type " +
                         packet->type_key());
  }
  return packet;
}

}  // namespace rir
