#include "engine/runtime/node_runner.h"

#include <algorithm>
#include <mutex>
#include <set>

#include "engine/runtime/graph.h"
#include "engine/runtime/scheduler_internal.h"

namespace rir {

namespace {

using internal::CallContext;
using internal::GuardedCall;
using internal::PortTable;

// Collects what the node emits, checking like the scheduler does.
class RunnerSink : public internal::EmitSink {
 public:
  RunnerSink(const PortTable& ports,
             std::map<std::string, std::vector<Packet>>* outputs,
             std::vector<std::string>* statuses)
      : ports_(ports), outputs_(outputs), statuses_(statuses) {}
  void StartCall() { emitted_.clear(); }
  Status EmitStream(int out, Packet packet) override {
    if (!emitted_.insert(out).second) {
      return AlreadyExistsError("emitted twice at tick " +
                                std::to_string(packet.tick()));
    }
    (*outputs_)[ports_.outputs[out].name].push_back(std::move(packet));
    return Status::Ok();
  }
  Status EmitSide(int out, Packet packet) override {
    std::vector<Packet>& list = (*outputs_)[ports_.outputs[out].name];
    if (!list.empty()) {
      return AlreadyExistsError(
          "side output was already set (side outputs "
          "are set once per run)");
    }
    list.push_back(std::move(packet));
    return Status::Ok();
  }
  void SetExpectedTicks(int64_t) override {}
  void SetStatus(const std::string& text) override {
    std::lock_guard<std::mutex> lock(mu_);
    statuses_->push_back(text);
  }

 private:
  const PortTable& ports_;
  std::map<std::string, std::vector<Packet>>* outputs_;
  std::mutex mu_;  // SetStatus may come from the node's own threads
  std::vector<std::string>* statuses_;
  std::set<int> emitted_;
};

bool ByTick(const Packet& a, const Packet& b) { return a.tick() < b.tick(); }

}  // namespace

NodeRunner::NodeRunner(const std::string& node_yaml,
                       const NodeRegistry& registry)
    : registry_(registry) {
  Diagnostics diags;
  NodeConfig config = ParseNodeString(node_yaml, "<NodeRunner>", &diags);
  if (!diags.empty()) {
    status_ = diags.ToStatus();
    return;
  }
  type_ = config.type;
  name_ = config.name.empty() ? config.type : config.name;
  const NodeTypeEntry* entry = registry_.Find(type_);
  if (entry == nullptr) {
    std::string message = "unknown node type '" + type_ + "'";
    std::string closest = registry_.ClosestName(type_);
    if (!closest.empty()) message += "; did you mean '" + closest + "'?";
    status_ = NotFoundError(message);
    return;
  }
  params_ = ResolveNodeParams(config, entry->contract, "", &diags);
  if (!diags.empty()) status_ = diags.ToStatus();
}

void NodeRunner::AddInput(const std::string& port, Packet packet) {
  inputs_[port].push_back(std::move(packet));
}

void NodeRunner::SetSide(const std::string& port, Packet packet) {
  sides_[port] = std::move(packet);
}

const std::vector<Packet>& NodeRunner::Outputs(const std::string& port) const {
  static const std::vector<Packet> kNone;
  auto it = outputs_.find(port);
  return it == outputs_.end() ? kNone : it->second;
}

Status NodeRunner::Run() {
  if (!status_.ok()) return status_;
  outputs_.clear();
  counters_.clear();
  const NodeTypeEntry* entry = registry_.Find(type_);
  if (entry == nullptr) return NotFoundError("unknown node type " + type_);
  const std::string label = internal::NodeLabel(name_, type_);
  std::unique_ptr<Node> node;
  Status made = GuardedCall(label, kSideTick, "create", [&]() {
    StatusOr<std::unique_ptr<Node>> created = registry_.Create(type_);
    if (!created.ok()) return created.status();
    node = std::move(created).value();
    return node ? Status::Ok() : InternalError("factory returned null");
  });
  if (!made.ok()) return made;
  return RunNode(node.get(), *entry);
}

Status NodeRunner::RunNode(Node* node, const NodeTypeEntry& entry) {
  const NodeContract& contract = entry.contract;
  const NodeRole role = contract.Role();
  const std::string label = internal::NodeLabel(name_, type_);
  // Every port given data counts as connected; stream ids are port indices.
  PortTable ports;
  for (const PortSpec& p : contract.inputs) {
    bool given = p.kind == PortKind::kSide ? sides_.count(p.name) > 0
                                           : inputs_.count(p.name) > 0;
    ports.inputs.push_back(
        {p.name, p.kind, p.optional, p.collect,
         given ? static_cast<int>(ports.inputs.size()) : -1});
  }
  for (const PortSpec& p : contract.outputs) {
    ports.outputs.push_back(
        {p.name, p.kind, p.type_key, static_cast<int>(ports.outputs.size())});
  }
  auto check_port = [&](const std::string& port, PortKind kind) -> Status {
    int i = ports.FindInput(port);
    if (i < 0) {
      return NotFoundError(label + ": no input port '" + port + "'");
    }
    if (ports.inputs[i].kind != kind) {
      return InvalidArgumentError(label + ": input port " + port + " is a " +
                                  (kind == PortKind::kSide
                                       ? "stream port: use AddInput"
                                       : "side port: use SetSide"));
    }
    return Status::Ok();
  };
  for (const auto& [port, packets] : inputs_) {
    RIR_RETURN_IF_ERROR(check_port(port, PortKind::kStream));
  }
  for (const auto& [port, packet] : sides_) {
    RIR_RETURN_IF_ERROR(check_port(port, PortKind::kSide));
  }
  const size_t n_in = ports.inputs.size();
  std::vector<const Packet*> inputs(n_in, nullptr);
  std::vector<const std::vector<Packet>*> collected(n_in, nullptr);
  std::map<std::string, std::vector<Packet>> sorted;
  for (size_t k = 0; k < n_in; ++k) {
    const PortTable::In& in = ports.inputs[k];
    if (in.kind == PortKind::kSide) {
      auto it = sides_.find(in.name);
      if (it != sides_.end()) {
        inputs[k] = &it->second;
      } else if (!in.optional) {
        return FailedPreconditionError(label + ": side input " + in.name +
                                       " is required: call SetSide()");
      }
    } else if (in.stream >= 0) {
      std::vector<Packet>& list = sorted[in.name] = inputs_.at(in.name);
      std::stable_sort(list.begin(), list.end(), ByTick);
      collected[k] = &list;
    }
  }

  RunnerSink sink(ports, &outputs_, &statuses_);
  bool run_failed = false;  // for Close
  auto call = [&](const char* what, int64_t tick, double stamp_s, bool streams,
                  auto&& fn) {
    // As in a run, only collectors see whole streams.
    CallContext ctx(params_, name_, ports, tick, stamp_s, inputs.data(),
                    role == NodeRole::kCollector ? collected.data() : nullptr,
                    &sink);
    ctx.set_streams_allowed(streams);
    ctx.set_run_failed(run_failed);
    sink.StartCall();
    Status status = GuardedCall(label, tick, what, [&]() { return fn(ctx); });
    for (const auto& [name, value] : ctx.counters()) counters_[name] += value;
    return status;
  };
  auto process = [node](NodeContext& ctx) { return node->Process(ctx); };

  RIR_RETURN_IF_ERROR(
      call("Open", kSideTick, 0.0, false,
           [node](NodeContext& ctx) { return node->Open(ctx); }));
  Status status;
  if (role == NodeRole::kSource) {
    for (int64_t t = 0; t < max_source_ticks_; ++t) {
      status = call("Process", t, 0.0, true, process);
      if (status.IsStop()) {
        status = Status::Ok();
        break;
      }
      if (!status.ok()) break;
    }
  } else if (role == NodeRole::kStream) {
    // Stream inputs are given per port; a tick's packets are matched by tick.
    std::map<int64_t, std::vector<const Packet*>> ticks;
    for (size_t k = 0; k < n_in && status.ok(); ++k) {
      if (collected[k] == nullptr) continue;
      for (const Packet& p : *collected[k]) {
        std::vector<const Packet*>& row = ticks[p.tick()];
        row.resize(n_in, nullptr);
        if (row[k] != nullptr) {
          status = InvalidArgumentError(
              label + ": input port " + ports.inputs[k].name +
              ": two packets at tick " + std::to_string(p.tick()));
          break;
        }
        row[k] = &p;
      }
    }
    for (auto& [tick, row] : ticks) {
      if (!status.ok()) break;
      bool missing = false;
      const Packet* first = nullptr;
      for (size_t k = 0; k < n_in; ++k) {
        const PortTable::In& in = ports.inputs[k];
        if (in.kind != PortKind::kStream || in.stream < 0) continue;
        if (row[k] == nullptr && !in.optional) missing = true;
        if (row[k] != nullptr && first == nullptr) first = row[k];
        inputs[k] = row[k];
      }
      if (missing) continue;  // as in a graph: required input absent
      status = call("Process", tick, first->timestamp_s(), true, process);
      if (status.IsStop()) {
        status =
            FailedPreconditionError(label + ": tick " + std::to_string(tick) +
                                    ": Process returned Stop, but only "
                                    "sources may");
      }
    }
  } else {
    status = call("Process", kSideTick, 0.0, false, process);
    if (status.IsStop()) {
      status = FailedPreconditionError(
          label + ": Process returned Stop, but only sources may");
    }
  }
  run_failed = !status.ok();
  Status closed = call("Close", kSideTick, 0.0, false,
                       [node](NodeContext& ctx) { return node->Close(ctx); });
  if (status.ok() && !closed.ok() && !closed.IsStop()) status = closed;
  return status;
}

}  // namespace rir
