#pragma once
// Ports of a node: their specs, and typed port constants.
//
// A node declares each port once, as a constant whose type carries the
// payload type, the kind (stream or side), the direction and, for stream
// inputs, whether the whole stream is collected:
//
//   class Scale : public rir::Node {
//    public:
//     static constexpr rir::StreamIn<double> kIn{"IN", "numbers"};
//     static constexpr rir::SideIn<double> kOffset{"OFFSET", "added",
//                                                  rir::kOptionalPort};
//     static constexpr rir::StreamOut<double> kOut{"OUT", "scaled numbers"};
//     static rir::NodeContract Contract() {
//       rir::NodeContract c("demo/Scale", "Multiplies a number.");
//       c.Input(kIn).Input(kOffset).Output(kOut);
//       return c;
//     }
//     rir::Status Process(rir::NodeContext& ctx) override {
//       RIR_ASSIGN_OR_RETURN(const double* x, ctx.Input(kIn));
//       // An optional port: nullptr when unconnected or empty.
//       RIR_ASSIGN_OR_RETURN(const double* offset, ctx.Input(kOffset));
//       return ctx.Emit(kOut, *x * 2 + (offset ? *offset : 0.0));
//     }
//   };
//
// Contract() and Process() use the same constant, so a misspelt port is a
// compile error, an input used as an output does not compile, and the value
// emitted must be of the port's type. The NodeContext overloads are in
// node.h: Input(StreamIn/SideIn) -> StatusOr<const T*>, Input(CollectIn) ->
// StatusOr<std::vector<const T*>> (the whole stream, in tick order),
// Emit(StreamOut/SideOut, T), EmitAt(StreamOut, T, tick, stamp), and
// InputPacket/Collected/IsConnected/EmitPacket taking a port. A port of any
// payload type (a generic writer, core/Stride) has T = AnyPayload and is
// read as packets (InputPacket, Collected).
//
// The string-based PortSpec API (StreamPort<T>("IN", ...), ctx.Input<T>("IN"))
// keeps working for nodes that do not declare constants.

#include <string>
#include <vector>
#include <type_traits>

#include "engine/runtime/packet.h"

namespace rir {

enum class PortKind { kStream, kSide };

struct PortSpec {
  std::string name;      // UPPER_CASE by convention: "FRAMES", "RIG"
  PortKind kind = PortKind::kStream;
  std::string type_key;  // registered payload key; "*" accepts any type
  std::string doc;
  bool optional = false;
  bool collect = false;  // stream inputs only: deliver the whole stream once
  // Inputs: the value must descend from the same source nodes as input
  // `same_source_as` (e.g. a TRAJECTORY combined with a SEQUENCE); `rir
  // validate` checks it on the graph's edges. Empty: no rule.
  std::string same_source_as;
  // Ports of artifact records (rir.Artifacts): on an output, the kinds of
  // file it may list; on an input, the kinds its producer must list. `rir
  // validate` checks that every kind an input needs is one its producer
  // declares.
  std::vector<std::string> artifacts;

  PortSpec& Optional() {
    optional = true;
    return *this;
  }
  PortSpec& Collect() {
    collect = true;
    return *this;
  }
  PortSpec& SameSourceAs(std::string port) {
    same_source_as = std::move(port);
    return *this;
  }
  PortSpec& Artifacts(std::vector<std::string> kinds) {
    artifacts = std::move(kinds);
    return *this;
  }
};

template <typename T>
PortSpec StreamPort(std::string name, std::string doc) {
  return PortSpec{std::move(name), PortKind::kStream, TypeKey<T>(),
                  std::move(doc)};
}
template <typename T>
PortSpec SidePort(std::string name, std::string doc) {
  return PortSpec{std::move(name), PortKind::kSide, TypeKey<T>(),
                  std::move(doc)};
}
// A port of any payload type (e.g. a generic writer).
PortSpec AnyStreamPort(std::string name, std::string doc);
PortSpec AnySidePort(std::string name, std::string doc);

// The payload type of a typed port that accepts any type (key "*").
struct AnyPayload {};

enum class PortDir { kIn, kOut };
// Passed to a port constant: an input the graph may leave unconnected.
enum class PortNeed { kRequired, kOptional };
inline constexpr PortNeed kOptionalPort = PortNeed::kOptional;

// A typed port constant; use the aliases below.
template <typename T, PortKind K, PortDir D, bool Collect>
class Port {
 public:
  using Payload = T;
  static constexpr PortKind kKind = K;
  static constexpr PortDir kDir = D;
  static constexpr bool kCollect = Collect;

  constexpr Port(const char* name, const char* doc,
                 PortNeed need = PortNeed::kRequired)
      : name_(name), doc_(doc), optional_(need == PortNeed::kOptional) {}

  const char* name() const { return name_; }
  bool optional() const { return optional_; }

  // The spec that NodeContract::Input/Output record.
  PortSpec Spec() const {
    PortSpec spec;
    spec.name = name_;
    spec.kind = K;
    if constexpr (std::is_same_v<T, AnyPayload>) {
      spec.type_key = "*";
    } else {
      spec.type_key = TypeKey<T>();
    }
    spec.doc = doc_;
    spec.optional = optional_;
    spec.collect = Collect;
    return spec;
  }

 private:
  const char* name_;
  const char* doc_;
  bool optional_;
};

// This tick's packet of a stream.
template <typename T>
using StreamIn = Port<T, PortKind::kStream, PortDir::kIn, false>;
// The whole stream, once, after it ended (a collector's input).
template <typename T>
using CollectIn = Port<T, PortKind::kStream, PortDir::kIn, true>;
template <typename T>
using SideIn = Port<T, PortKind::kSide, PortDir::kIn, false>;
template <typename T>
using StreamOut = Port<T, PortKind::kStream, PortDir::kOut, false>;
template <typename T>
using SideOut = Port<T, PortKind::kSide, PortDir::kOut, false>;

namespace port_internal {
// Keeps the emitted value's type from taking part in deduction: the port
// alone says what T is (an int emitted on a SideOut<int64_t> converts).
template <typename T>
struct Identity {
  using type = T;
};
template <typename T>
using NonDeduced = typename Identity<T>::type;
}  // namespace port_internal

}  // namespace rir
