#pragma once
// Node: the unit of work of a graph.
//
// A node type is a class deriving from Node with a static contract. Ports
// are typed constants (ports.h) used in Contract() and in Process(); params
// are either bound to the fields of an options struct (param_binding.h) or
// declared with ParamSpec (params.h):
//
//   struct ScaleOptions {
//     double factor = 2.0;
//   };
//   const rir::ParamBinding<ScaleOptions>& ScaleParams() {
//     static const rir::ParamBinding<ScaleOptions> b = [] {
//       rir::ParamBinding<ScaleOptions> b;
//       b.Bind("factor", &ScaleOptions::factor, "multiplier").Min(0);
//       return b;
//     }();
//     return b;
//   }
//
//   class Scale : public rir::Node {
//    public:
//     static constexpr rir::StreamIn<double> kIn{"IN", "numbers"};
//     static constexpr rir::StreamOut<double> kOut{"OUT", "scaled numbers"};
//     static rir::NodeContract Contract() {
//       rir::NodeContract c("demo/Scale", "Multiplies a number.");
//       c.Input(kIn).Output(kOut);
//       ScaleParams().AddTo(&c.params);  // factor: double = 2, >= 0
//       c.concurrency = rir::Concurrency::kParallel;
//       return c;
//     }
//     rir::Status Process(rir::NodeContext& ctx) override {
//       const ScaleOptions o = ScaleParams().Apply(ctx.params());
//       RIR_ASSIGN_OR_RETURN(const double* x, ctx.Input(kIn));
//       return ctx.Emit(kOut, *x * o.factor);
//     }
//   };
//
// (A node that reads its options in Open keeps them in a member; Apply per
// tick is cheap for a few fields.) The string API (c.Input(StreamPort<T>(
// "IN", ...)), ctx.Input<T>("IN"), c.params.Double(...), params.GetDouble)
// keeps working for nodes not yet declared this way.
//
// What the contract's ports decide (the node's "role"):
//  - source:    no stream inputs, at least one stream output. Process is
//               called once per tick, in order, until it returns
//               Status::Stop(). Sources are always serial.
//  - stream:    at least one non-collect stream input. Process is called once
//               per tick with that tick's packets (optional ports may be
//               empty). Outputs are emitted for the current tick; a node may
//               emit nothing for a tick (the tick is then absent downstream
//               on that stream).
//  - collector: at least one `collect` stream input. Process is called once,
//               after every collected stream ended, with all packets in tick
//               order. It produces side outputs only.
//  - side:      only side inputs and outputs. Process is called once, before
//               any stream flows.
// Side inputs are available in Open and in every Process call.
//
// Lifecycle: Open once, Process (per tick or once), Close once — Close is
// called whenever Open succeeded, even if the run failed (then
// NodeContext::run_failed() is true).
//
// Concurrency: kSerial nodes are called from one thread at a time, in tick
// order (the thread may change). kParallel nodes must keep no state between
// ticks: the scheduler calls Process of several ticks at once on one instance.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/runtime/packet.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/params.h"
#include "engine/runtime/ports.h"
#include "engine/runtime/status.h"

namespace rir {

enum class Concurrency { kSerial, kParallel };

enum class NodeRole { kSource, kStream, kCollector, kSide };
const char* NodeRoleName(NodeRole role);

struct NodeContract {
  NodeContract() = default;
  NodeContract(std::string type_name, std::string doc_line)
      : type(std::move(type_name)), doc(std::move(doc_line)) {}

  std::string type;  // "domain/CamelCase"
  std::string doc;   // one line
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
  ParamSpec params;
  Concurrency concurrency = Concurrency::kSerial;
  // Run cache (run_cache.h). `version` is part of every cache key of the
  // type: raise it when a change alters what the node computes. `cacheable`
  // (side nodes and collectors only) says that the side outputs are a
  // function of the params, the inputs and the files of the input-path
  // params alone, and that the node writes nothing but its OutputFile
  // params: then `rir run --resume` may reuse stored side values (and
  // restore those files) instead of running the node.
  int version = 1;
  bool cacheable = false;

  NodeContract& Input(PortSpec port) {
    inputs.push_back(std::move(port));
    return *this;
  }
  NodeContract& Output(PortSpec port) {
    outputs.push_back(std::move(port));
    return *this;
  }
  // Typed port constants (ports.h); an output passed to Input (or the
  // reverse) does not compile.
  template <typename T, PortKind K, bool C>
  NodeContract& Input(const Port<T, K, PortDir::kIn, C>& port) {
    return Input(port.Spec());
  }
  template <typename T, PortKind K>
  NodeContract& Output(const Port<T, K, PortDir::kOut, false>& port) {
    return Output(port.Spec());
  }
  const PortSpec* FindInput(const std::string& name) const;
  const PortSpec* FindOutput(const std::string& name) const;
  NodeRole Role() const;
  // Structural checks of the contract itself (names unique, collect only on
  // stream inputs, collectors have no stream outputs, sources are serial).
  Status Check() const;
};

// What a node sees of the run during Open, Process and Close. One context
// per call; not shared between threads.
class NodeContext {
 public:
  virtual ~NodeContext() = default;

  virtual const Params& params() const = 0;
  virtual const std::string& node_name() const = 0;
  // Current tick and timestamp (sources: the tick to produce; kSideTick in
  // Open, Close and for collectors/side nodes).
  virtual int64_t tick() const = 0;
  virtual double timestamp_s() const = 0;

  // This tick's packet on stream input `port`, or a side input's value.
  // Empty packet when an optional port is unconnected or has no packet for
  // this tick.
  virtual Packet InputPacket(const std::string& port) const = 0;
  // All packets of a collect input, in tick order.
  virtual const std::vector<Packet>& Collected(
      const std::string& port) const = 0;
  // True when the input port is connected in the graph.
  virtual bool IsConnected(const std::string& port) const = 0;
  // True when the graph names a stream for output `port` (a source may skip
  // the work of a stream nobody asked for).
  virtual bool IsOutputConnected(const std::string& port) const {
    return true;
  }

  // Emits on an output port. Stream outputs take the packet's tick as given
  // (sources and stream nodes must emit at the current tick); side outputs
  // may be set once.
  virtual Status EmitPacket(const std::string& port, Packet packet) = 0;

  // Sources: total number of ticks when known (for progress and ETA).
  virtual void SetExpectedTicks(int64_t total) = 0;
  // Free-form counters that end up in the run report under the node.
  virtual void AddCounter(const std::string& name, double delta) = 0;
  // What a long call is doing now, for whoever watches the run (e.g. a
  // collector's stages after the streams ended: "pose graph, round 1"). The
  // text (one line) is shown on the progress line as "<node>: <text>" until
  // the next status, and kept with the time since the run started in the
  // run report (`status`, the first 1,000 per node). Meant for stages, not
  // items: a few calls per second at most. May be called from threads the
  // call started, while the call lasts.
  virtual void SetStatus(const std::string& text) = 0;
  // In Close: true when the run failed (this node's or another node's
  // error), so that a writer discards what it has not completed instead of
  // publishing it as a whole. False in Open and Process.
  virtual bool run_failed() const { return false; }

  // Typed helpers.
  template <typename T>
  StatusOr<const T*> Input(const std::string& port) const {
    Packet p = InputPacket(port);
    if (p.IsEmpty()) {
      return FailedPreconditionError("input port " + port +
                                     " has no packet");
    }
    StatusOr<const T*> value = p.Get<T>();
    if (!value.ok()) return value.status().WithContext("input port " + port);
    return value;
  }
  template <typename T>
  Status Emit(const std::string& port, T value) {
    return EmitPacket(port, Packet::Make<T>(std::move(value), tick(),
                                            timestamp_s()));
  }
  // Emits at an explicit tick (sources).
  template <typename T>
  Status EmitAt(const std::string& port, T value, int64_t tick_index,
                double stamp_s) {
    return EmitPacket(port,
                      Packet::Make<T>(std::move(value), tick_index, stamp_s));
  }

  // Typed port constants (ports.h).
  //
  // This tick's value of a stream input, or a side input's value. An
  // optional port gives nullptr when unconnected or without a packet; a
  // required one an error naming the port.
  template <typename T, PortKind K>
  StatusOr<const T*> Input(const Port<T, K, PortDir::kIn, false>& port) const {
    static_assert(!std::is_same_v<T, AnyPayload>,
                  "a port of any type is read with InputPacket");
    if (port.optional() && InputPacket(port).IsEmpty()) {
      return static_cast<const T*>(nullptr);
    }
    return Input<T>(std::string(port.name()));
  }
  // All values of a collect input, in tick order. They live as long as the
  // collected packets, i.e. until the node's Process call returns.
  template <typename T>
  StatusOr<std::vector<const T*>> Input(const CollectIn<T>& port) const {
    static_assert(!std::is_same_v<T, AnyPayload>,
                  "a port of any type is read with Collected");
    std::vector<const T*> values;
    for (const Packet& p : Collected(port)) {
      StatusOr<const T*> v = p.Get<T>();
      if (!v.ok()) {
        return v.status().WithContext(std::string("input port ") +
                                      port.name());
      }
      values.push_back(*v);
    }
    return values;
  }
  template <typename T, PortKind K, bool C>
  Packet InputPacket(const Port<T, K, PortDir::kIn, C>& port) const {
    return InputPacket(std::string(port.name()));
  }
  template <typename T>
  const std::vector<Packet>& Collected(const CollectIn<T>& port) const {
    return Collected(std::string(port.name()));
  }
  template <typename T, PortKind K, bool C>
  bool IsConnected(const Port<T, K, PortDir::kIn, C>& port) const {
    return IsConnected(std::string(port.name()));
  }
  template <typename T, PortKind K>
  Status Emit(const Port<T, K, PortDir::kOut, false>& port,
              port_internal::NonDeduced<T> value) {
    static_assert(!std::is_same_v<T, AnyPayload>,
                  "a port of any type is written with EmitPacket");
    return Emit<T>(std::string(port.name()), std::move(value));
  }
  template <typename T>
  Status EmitAt(const StreamOut<T>& port, port_internal::NonDeduced<T> value,
                int64_t tick_index, double stamp_s) {
    return EmitAt<T>(std::string(port.name()), std::move(value), tick_index,
                     stamp_s);
  }
  template <typename T, PortKind K>
  Status EmitPacket(const Port<T, K, PortDir::kOut, false>& port,
                    Packet packet) {
    return EmitPacket(std::string(port.name()), std::move(packet));
  }
};

class Node {
 public:
  virtual ~Node() = default;
  virtual Status Open(NodeContext& ctx) { return Status::Ok(); }
  virtual Status Process(NodeContext& ctx) = 0;
  virtual Status Close(NodeContext& ctx) { return Status::Ok(); }
};

using NodeFactory = std::function<std::unique_ptr<Node>()>;

}  // namespace rir
