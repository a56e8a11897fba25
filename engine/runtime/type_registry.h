#pragma once
// TypeRegistry: payload type key -> human name and optional save/load, so
// that generic writers and caches can persist any payload. Owned by the host
// (one per process, see Global()); plugins add their types from their
// registration function.

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "engine/runtime/packet.h"
#include "engine/runtime/status.h"

namespace rir {

struct TypeInfo {
  std::string key;         // "rir.RigFrame"
  std::string human_name;  // "rig frame (one RGB-D image per camera)"
  // Optional: writes the payload of `packet` to `path` (a file or folder).
  std::function<Status(const Packet& packet, const std::string& path)> save;
  // Optional: reads a payload back; the packet's tick is kSideTick.
  std::function<StatusOr<Packet>(const std::string& path)> load;
  // Optional: the payload as bytes and back, for the run cache
  // (run_cache.h). decode(encode(p)) must be bit-identical to p's payload:
  // a reused value stands for a computed one. See type_codec.h.
  std::function<StatusOr<std::string>(const Packet& packet)> encode;
  std::function<StatusOr<Packet>(std::string_view bytes)> decode;
};

class TypeRegistry {
 public:
  // The process-wide registry.
  static TypeRegistry& Global();

  // Registers `info`. Registering the same key twice is allowed only if the
  // human name is identical (several plugins may share vision types); a
  // different name for a known key is kAlreadyExists.
  Status Register(TypeInfo info);

  // nullptr when unknown.
  const TypeInfo* Find(const std::string& key) const;
  bool Has(const std::string& key) const { return Find(key) != nullptr; }
  std::vector<std::string> Keys() const;

  // Name for messages: "rir.Rig (camera rig)", or just the key if unknown.
  std::string Describe(const std::string& key) const;

  // Save/load through the registered functions; kUnimplemented if absent.
  Status Save(const Packet& packet, const std::string& path) const;
  StatusOr<Packet> Load(const std::string& key, const std::string& path) const;
  // Encode/decode through the registered codec; kUnimplemented if absent.
  bool HasCodec(const std::string& key) const;
  StatusOr<std::string> Encode(const Packet& packet) const;
  StatusOr<Packet> Decode(const std::string& key, std::string_view bytes) const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, TypeInfo> types_;
};

}  // namespace rir
