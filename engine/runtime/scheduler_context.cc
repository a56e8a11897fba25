// The NodeContext of scheduler and NodeRunner calls, and the error context
// of node calls.

#include <string>

#include "engine/runtime/scheduler_internal.h"

namespace rir::internal {

int PortTable::FindInput(const std::string& name) const {
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int PortTable::FindOutput(const std::string& name) const {
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Packet CallContext::InputPacket(const std::string& port) const {
  int i = ports_.FindInput(port);
  if (i < 0 || inputs_ == nullptr || inputs_[i] == nullptr) return Packet();
  return *inputs_[i];
}

const std::vector<Packet>& CallContext::Collected(
    const std::string& port) const {
  // A static empty vector keeps the reference valid for unknown ports and
  // calls that collect nothing.
  static const std::vector<Packet> kNone;
  int i = ports_.FindInput(port);
  if (i < 0 || collected_ == nullptr || collected_[i] == nullptr) return kNone;
  return *collected_[i];
}

bool CallContext::IsConnected(const std::string& port) const {
  int i = ports_.FindInput(port);
  return i >= 0 && ports_.inputs[i].stream >= 0;
}

bool CallContext::IsOutputConnected(const std::string& port) const {
  int i = ports_.FindOutput(port);
  return i >= 0 && ports_.outputs[i].stream >= 0;
}

Status CallContext::EmitPacket(const std::string& port, Packet packet) {
  int i = ports_.FindOutput(port);
  if (i < 0) {
    std::string known;
    for (const PortTable::Out& o : ports_.outputs) {
      known += known.empty() ? o.name : ", " + o.name;
    }
    return NotFoundError("no output port '" + port + "' (outputs: " +
                         (known.empty() ? "none" : known) + ")");
  }
  const PortTable::Out& out = ports_.outputs[i];
  if (packet.IsEmpty()) {
    return InvalidArgumentError("output port " + port +
                                ": cannot emit an empty packet");
  }
  if (out.type_key != "*" && packet.type_key() != out.type_key) {
    return InvalidArgumentError("output port " + port + ": emitted type " +
                                packet.type_key() + ", port declares " +
                                out.type_key);
  }
  Status status;
  if (out.kind == PortKind::kSide) {
    status = sink_->EmitSide(i, packet.At(kSideTick, packet.timestamp_s()));
  } else {
    if (!streams_allowed_) {
      return FailedPreconditionError(
          "output port " + port +
          ": stream packets can only be emitted from Process of a source "
          "or stream node");
    }
    if (packet.tick() != tick_) {
      return InvalidArgumentError("output port " + port + ": packet tick " +
                                  std::to_string(packet.tick()) +
                                  " is not the current tick " +
                                  std::to_string(tick_));
    }
    status = sink_->EmitStream(i, std::move(packet));
  }
  if (status.ok()) ++packets_out_;
  return status.ok() ? status : status.WithContext("output port " + port);
}

void CallContext::SetExpectedTicks(int64_t total) {
  sink_->SetExpectedTicks(total);
}

void CallContext::AddCounter(const std::string& name, double delta) {
  counters_[name] += delta;
}

void CallContext::SetStatus(const std::string& text) { sink_->SetStatus(text); }

std::string NodeLabel(const std::string& name, const std::string& type) {
  return "node '" + name + "' (type " + type + ")";
}

Status AddCallContext(Status status, const std::string& label, int64_t tick,
                      const char* call) {
  status = std::move(status).WithContext(call);
  if (tick != kSideTick) {
    status = std::move(status).WithContext("tick " + std::to_string(tick));
  }
  return std::move(status).WithContext(label);
}

Status ExceptionStatus(const std::string& label, int64_t tick, const char* call,
                       const char* what) {
  Status status =
      InternalError(std::string(call) + " threw: " + (what ? what : ""));
  if (tick != kSideTick) {
    status = std::move(status).WithContext("tick " + std::to_string(tick));
  }
  return std::move(status).WithContext(label);
}

}  // namespace rir::internal
