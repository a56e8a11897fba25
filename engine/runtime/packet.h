#pragma once
// Packet: an immutable, shared payload with a tick index, a timestamp and a
// registered string type key.
//
// Types are identified by their key string ("rir.RigFrame"), never by typeid,
// so packets cross plugin library boundaries safely. A C++ type becomes a
// payload type by declaring its key once, in the header that defines it:
//
//   RIR_DECLARE_TYPE_KEY(rir::RigFrame, "rir.RigFrame");
//
// and (for save/load and human names) by registering a TypeInfo with the
// TypeRegistry (type_registry.h).

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "engine/runtime/status.h"

namespace rir {

// Specialised by RIR_DECLARE_TYPE_KEY for every payload type.
template <typename T>
struct TypeKeyOf;

// Key of a payload type, e.g. TypeKey<RigFrame>() == "rir.RigFrame".
template <typename T>
const char* TypeKey() {
  return TypeKeyOf<T>::kKey;
}

// Sentinel tick of a side value (one value for the whole run).
inline constexpr int64_t kSideTick = -1;

class Packet {
 public:
  // An empty packet (no payload); IsEmpty() is true.
  Packet() = default;

  // Wraps `value`; ownership moves into the packet.
  template <typename T>
  static Packet Make(T value, int64_t tick = kSideTick,
                     double timestamp_s = 0.0) {
    return Packet(std::make_shared<const T>(std::move(value)), TypeKey<T>(),
                  tick, timestamp_s);
  }

  // Wraps an existing shared payload (no copy).
  template <typename T>
  static Packet FromShared(std::shared_ptr<const T> value,
                           int64_t tick = kSideTick, double timestamp_s = 0.0) {
    return Packet(std::move(value), TypeKey<T>(), tick, timestamp_s);
  }

  bool IsEmpty() const { return payload_ == nullptr; }
  const std::string& type_key() const { return type_key_; }
  int64_t tick() const { return tick_; }
  double timestamp_s() const { return timestamp_s_; }

  // The same payload with another tick and timestamp.
  Packet At(int64_t tick, double timestamp_s) const {
    Packet p = *this;
    p.tick_ = tick;
    p.timestamp_s_ = timestamp_s;
    return p;
  }

  // Typed access. Fails with a clear status when the packet is empty or
  // holds another type ("expected rir.Rig, got rir.RigFrame").
  template <typename T>
  StatusOr<const T*> Get() const {
    RIR_RETURN_IF_ERROR(CheckType(TypeKey<T>()));
    return static_cast<const T*>(payload_.get());
  }

  // Like Get(), but shares ownership of the payload.
  template <typename T>
  StatusOr<std::shared_ptr<const T>> Share() const {
    RIR_RETURN_IF_ERROR(CheckType(TypeKey<T>()));
    return std::static_pointer_cast<const T>(payload_);
  }

  // Untyped payload, for type-erased code (savers in the TypeRegistry).
  const std::shared_ptr<const void>& raw() const { return payload_; }
  static Packet FromRaw(std::shared_ptr<const void> payload,
                        std::string type_key, int64_t tick = kSideTick,
                        double timestamp_s = 0.0) {
    return Packet(std::move(payload), std::move(type_key), tick, timestamp_s);
  }

  Status CheckType(const std::string& expected_key) const;

 private:
  Packet(std::shared_ptr<const void> payload, std::string type_key,
         int64_t tick, double timestamp_s)
      : payload_(std::move(payload)),
        type_key_(std::move(type_key)),
        tick_(tick),
        timestamp_s_(timestamp_s) {}

  std::shared_ptr<const void> payload_;
  std::string type_key_;
  int64_t tick_ = kSideTick;
  double timestamp_s_ = 0.0;
};

}  // namespace rir

// Declares the registered key of a payload type. Use at global namespace.
#define RIR_DECLARE_TYPE_KEY(Type, key_string)   \
  template <>                                    \
  struct rir::TypeKeyOf<Type> {                  \
    static constexpr const char* kKey = key_string; \
  }

// Keys of common standard types, so simple nodes need no own payload types.
#include <vector>
RIR_DECLARE_TYPE_KEY(bool, "std.bool");
RIR_DECLARE_TYPE_KEY(int64_t, "std.int64");
RIR_DECLARE_TYPE_KEY(double, "std.double");
RIR_DECLARE_TYPE_KEY(std::string, "std.string");
RIR_DECLARE_TYPE_KEY(std::vector<double>, "std.vector<double>");
RIR_DECLARE_TYPE_KEY(std::vector<std::string>, "std.vector<string>");
