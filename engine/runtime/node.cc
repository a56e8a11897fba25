#include "engine/runtime/node.h"

#include <set>
#include <utility>

namespace rir {

PortSpec AnyStreamPort(std::string name, std::string doc) {
  return PortSpec{std::move(name), PortKind::kStream, "*", std::move(doc)};
}

PortSpec AnySidePort(std::string name, std::string doc) {
  return PortSpec{std::move(name), PortKind::kSide, "*", std::move(doc)};
}

const char* NodeRoleName(NodeRole role) {
  switch (role) {
    case NodeRole::kSource:
      return "source";
    case NodeRole::kStream:
      return "stream";
    case NodeRole::kCollector:
      return "collector";
    case NodeRole::kSide:
      return "side";
  }
  return "unknown";
}

namespace {
const PortSpec* FindPort(const std::vector<PortSpec>& ports,
                         const std::string& name) {
  for (const PortSpec& p : ports) {
    if (p.name == name) return &p;
  }
  return nullptr;
}
}  // namespace

const PortSpec* NodeContract::FindInput(const std::string& name) const {
  return FindPort(inputs, name);
}

const PortSpec* NodeContract::FindOutput(const std::string& name) const {
  return FindPort(outputs, name);
}

NodeRole NodeContract::Role() const {
  bool stream_in = false;
  for (const PortSpec& p : inputs) {
    if (p.kind != PortKind::kStream) continue;
    if (p.collect) return NodeRole::kCollector;
    stream_in = true;
  }
  if (stream_in) return NodeRole::kStream;
  for (const PortSpec& p : outputs) {
    if (p.kind == PortKind::kStream) return NodeRole::kSource;
  }
  return NodeRole::kSide;
}

namespace {
Status CheckPorts(const std::vector<PortSpec>& ports, const char* what) {
  std::set<std::string> seen;
  for (const PortSpec& p : ports) {
    if (p.name.empty()) {
      return InvalidArgumentError(std::string(what) + " port with no name");
    }
    if (!seen.insert(p.name).second) {
      return InvalidArgumentError(std::string(what) + " port " + p.name +
                                  " is declared twice");
    }
    if (p.type_key.empty()) {
      return InvalidArgumentError(std::string(what) + " port " + p.name +
                                  " has no type key");
    }
  }
  return Status::Ok();
}
}  // namespace

Status NodeContract::Check() const {
  Status s = [&]() -> Status {
    if (type.empty()) return InvalidArgumentError("the type name is empty");
    RIR_RETURN_IF_ERROR(CheckPorts(inputs, "input"));
    RIR_RETURN_IF_ERROR(CheckPorts(outputs, "output"));
    bool collect = false, per_tick = false;
    for (const PortSpec& p : inputs) {
      if (p.collect && p.kind != PortKind::kStream) {
        return InvalidArgumentError("input port " + p.name +
                                    " is a side port marked collect; only "
                                    "stream inputs can be collected");
      }
      if (p.kind == PortKind::kStream) (p.collect ? collect : per_tick) = true;
    }
    if (collect && per_tick) {
      return InvalidArgumentError(
          "mixes collect and per-tick stream inputs; a node is either called "
          "per tick or once with whole streams");
    }
    for (const PortSpec& p : outputs) {
      if (p.collect) {
        return InvalidArgumentError("output port " + p.name +
                                    " is marked collect; only stream inputs "
                                    "can be collected");
      }
      if (collect && p.kind == PortKind::kStream) {
        return InvalidArgumentError(
            "collector has stream output " + p.name +
            "; a collector runs after its streams ended and can only produce "
            "side outputs");
      }
    }
    if (Role() == NodeRole::kSource && concurrency != Concurrency::kSerial) {
      return InvalidArgumentError(
          "a source must be serial (it produces ticks in order)");
    }
    if (version < 1) {
      return InvalidArgumentError("version " + std::to_string(version) +
                                  " is not >= 1");
    }
    if (cacheable &&
        (Role() != NodeRole::kSide && Role() != NodeRole::kCollector)) {
      return InvalidArgumentError(
          std::string("is cacheable but is a ") + NodeRoleName(Role()) +
          " node; only side nodes and collectors can be cached");
    }
    std::set<std::string> names;
    for (const ParamDef& d : params.defs()) {
      if (d.name.empty()) return InvalidArgumentError("parameter with no name");
      if (!names.insert(d.name).second) {
        return InvalidArgumentError("parameter " + d.name +
                                    " is declared twice");
      }
      if (d.type == ParamType::kEnum && d.choices.empty()) {
        return InvalidArgumentError("enum parameter " + d.name +
                                    " has no choices");
      }
      // A required parameter has no usable default by definition.
      if (d.required) continue;
      Status valid = d.Check(d.default_value);
      if (!valid.ok()) {
        return InvalidArgumentError("default of parameter " + d.name +
                                    " is invalid: " + valid.message());
      }
    }
    return Status::Ok();
  }();
  return s.WithContext("node contract " + (type.empty() ? "?" : type));
}

}  // namespace rir
