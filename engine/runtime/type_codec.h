#pragma once
// SetCodec: gives a TypeInfo its byte codec (TypeInfo::encode/decode) from
// two functions on the payload type, written with ByteWriter/ByteReader.
//
//   TypeInfo info{TypeKey<Pose2d>(), "planar base pose"};
//   SetCodec<Pose2d>(&info,
//       [](const Pose2d& p, ByteWriter& w) { w.F64(p.x_m); ... },
//       [](ByteReader& r, Pose2d* p) { p->x_m = r.F64(); ...; return true; });
//
// The decoder returns false for a value it finds inconsistent; a short
// buffer, or bytes left over, fail the decode as well. Decoders must set
// every field from the bytes (no re-normalising, no recomputing): a decoded
// value must be bit-identical to the encoded one.

#include <functional>
#include <string>
#include <string_view>
#include <utility>

#include "engine/runtime/byte_codec.h"
#include "engine/runtime/type_registry.h"

namespace rir {

template <typename T>
void SetCodec(TypeInfo* info, std::function<void(const T&, ByteWriter&)> enc,
              std::function<bool(ByteReader&, T*)> dec) {
  info->encode = [enc](const Packet& packet) -> StatusOr<std::string> {
    StatusOr<const T*> value = packet.Get<T>();
    if (!value.ok()) return value.status();
    ByteWriter w;
    enc(**value, w);
    return w.Take();
  };
  const std::string key = info->key;
  info->decode = [dec, key](std::string_view bytes) -> StatusOr<Packet> {
    ByteReader r(bytes);
    T value{};
    if (!dec(r, &value) || !r.AtEnd()) {
      return InvalidArgumentError("bytes are not a valid " + key);
    }
    return Packet::Make<T>(std::move(value));
  };
}

}  // namespace rir
