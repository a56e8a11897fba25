#include "engine/runtime/packet.h"

#include "engine/runtime/type_registry.h"

namespace rir {

Status Packet::CheckType(const std::string& expected_key) const {
  const TypeRegistry& types = TypeRegistry::Global();
  if (IsEmpty()) {
    return FailedPreconditionError("expected " + types.Describe(expected_key) +
                                   ", got an empty packet");
  }
  if (type_key_ != expected_key) {
    return InvalidArgumentError("expected " + types.Describe(expected_key) +
                                ", got " + types.Describe(type_key_));
  }
  return Status::Ok();
}

}  // namespace rir
