#pragma once
// Internal to the scheduler and NodeRunner (not a public API): the port table
// of a node instance, the NodeContext used for every call, and the guarded
// call that turns failures and exceptions into statuses naming node, tick
// and call.

#include <cstdint>
#include <exception>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/runtime/packet.h"
#include "engine/runtime/params.h"
#include "engine/runtime/status.h"

namespace rir::internal {

// The ports of one node instance, resolved against its graph wiring. Stream
// ids index the run's streams; -1 means "not connected".
struct PortTable {
  struct In {
    std::string name;
    PortKind kind = PortKind::kStream;
    bool optional = false;
    bool collect = false;
    int stream = -1;
  };
  struct Out {
    std::string name;
    PortKind kind = PortKind::kStream;
    std::string type_key;
    int stream = -1;
  };
  std::vector<In> inputs;
  std::vector<Out> outputs;

  // Index of the port, or -1. Linear: nodes have a handful of ports.
  int FindInput(const std::string& name) const;
  int FindOutput(const std::string& name) const;
};

// Builds the table from a contract; `wiring_in`/`wiring_out` map port names
// to stream names and `stream_id` resolves a stream name (-1 if unknown).
template <typename StreamIdFn>
PortTable MakePortTable(const NodeContract& contract,
                        const std::map<std::string, std::string>& wiring_in,
                        const std::map<std::string, std::string>& wiring_out,
                        StreamIdFn stream_id) {
  PortTable table;
  for (const PortSpec& p : contract.inputs) {
    PortTable::In in{p.name, p.kind, p.optional, p.collect, -1};
    auto it = wiring_in.find(p.name);
    if (it != wiring_in.end()) in.stream = stream_id(it->second);
    table.inputs.push_back(std::move(in));
  }
  for (const PortSpec& p : contract.outputs) {
    PortTable::Out out{p.name, p.kind, p.type_key, -1};
    auto it = wiring_out.find(p.name);
    if (it != wiring_out.end()) out.stream = stream_id(it->second);
    table.outputs.push_back(std::move(out));
  }
  return table;
}

// Where a context's emitted packets go. Called on the node's thread.
class EmitSink {
 public:
  virtual ~EmitSink() = default;
  // `out` indexes PortTable::outputs; the packet is already checked.
  virtual Status EmitStream(int out, Packet packet) = 0;
  virtual Status EmitSide(int out, Packet packet) = 0;
  virtual void SetExpectedTicks(int64_t total) = 0;
  // NodeContext::SetStatus of the sink's node; thread-safe.
  virtual void SetStatus(const std::string& text) = 0;
};

// The NodeContext of one call. Inputs are given per input port index
// (nullptr = no packet); collected streams likewise.
class CallContext : public NodeContext {
 public:
  CallContext(const Params& params, const std::string& node_name,
              const PortTable& ports, int64_t tick, double timestamp_s,
              const Packet* const* inputs,
              const std::vector<Packet>* const* collected, EmitSink* sink)
      : params_(params),
        node_name_(node_name),
        ports_(ports),
        tick_(tick),
        timestamp_s_(timestamp_s),
        inputs_(inputs),
        collected_(collected),
        sink_(sink) {}

  const Params& params() const override { return params_; }
  const std::string& node_name() const override { return node_name_; }
  int64_t tick() const override { return tick_; }
  double timestamp_s() const override { return timestamp_s_; }
  Packet InputPacket(const std::string& port) const override;
  const std::vector<Packet>& Collected(const std::string& port) const override;
  bool IsConnected(const std::string& port) const override;
  bool IsOutputConnected(const std::string& port) const override;
  Status EmitPacket(const std::string& port, Packet packet) override;
  void SetExpectedTicks(int64_t total) override;
  void AddCounter(const std::string& name, double delta) override;
  void SetStatus(const std::string& text) override;
  bool run_failed() const override { return run_failed_; }

  // Counters added during this call.
  std::map<std::string, double>& counters() { return counters_; }
  int64_t packets_out() const { return packets_out_; }
  // Whether stream emission is allowed (false in Open/Close and for
  // collectors and side nodes).
  void set_streams_allowed(bool allowed) { streams_allowed_ = allowed; }
  void set_run_failed(bool failed) { run_failed_ = failed; }

 private:
  const Params& params_;
  const std::string& node_name_;
  const PortTable& ports_;
  int64_t tick_;
  double timestamp_s_;
  const Packet* const* inputs_;
  const std::vector<Packet>* const* collected_;
  EmitSink* sink_;
  bool streams_allowed_ = true;
  bool run_failed_ = false;
  int64_t packets_out_ = 0;
  std::map<std::string, double> counters_;
};

// "node 'x' (type demo/Y)"
std::string NodeLabel(const std::string& name, const std::string& type);

// Adds "<label>: tick T: <call>" context (tick omitted for kSideTick).
Status AddCallContext(Status status, const std::string& label, int64_t tick,
                      const char* call);
// kInternal "<label>: tick T: <call> threw: <what>".
Status ExceptionStatus(const std::string& label, int64_t tick, const char* call,
                       const char* what);

// Runs `fn` (returning Status). Failures get the call context; exceptions
// become kInternal statuses. OK and Stop pass through unchanged.
template <typename Fn>
Status GuardedCall(const std::string& label, int64_t tick, const char* call,
                   Fn&& fn) {
  Status status;
  try {
    status = fn();
  } catch (const std::exception& e) {
    return ExceptionStatus(label, tick, call, e.what());
  } catch (...) {
    return ExceptionStatus(label, tick, call, "unknown exception");
  }
  if (status.ok() || status.IsStop()) return status;
  return AddCallContext(std::move(status), label, tick, call);
}

}  // namespace rir::internal
