// The run plan: streams resolved to ids, nodes assigned to phases; and the
// RunState helpers shared by the phases.

#include <algorithm>
#include <map>
#include <string>

#include "engine/runtime/scheduler_run.h"

namespace rir::internal {

namespace {

thread_local int g_thread_index = 0;

void AddUnique(std::vector<int>* list, int value) {
  if (std::find(list->begin(), list->end(), value) == list->end()) {
    list->push_back(value);
  }
}

}  // namespace

int CurrentThreadIndex() { return g_thread_index; }
void SetCurrentThreadIndex(int index) { g_thread_index = index; }

Status BuildPlan(const ValidatedGraph& graph, Plan* plan) {
  std::map<std::string, int> ids;
  for (const auto& [stream, producer] : graph.producers) {
    const auto& [node_index, port] = producer;
    if (node_index < 0 || node_index >= static_cast<int>(graph.nodes.size())) {
      return InternalError("stream '" + stream + "' has no valid producer");
    }
    const PortSpec* spec =
        graph.nodes[node_index].entry->contract.FindOutput(port);
    if (spec == nullptr) {
      return InternalError("stream '" + stream + "': producer has no port " +
                           port);
    }
    ids[stream] = static_cast<int>(plan->streams.size());
    plan->streams.push_back(stream);
    plan->stream_producer.push_back(node_index);
    plan->stream_is_side.push_back(spec->kind == PortKind::kSide);
    plan->stream_collected.push_back(false);
  }
  auto stream_id = [&ids](const std::string& name) {
    auto it = ids.find(name);
    return it == ids.end() ? -1 : it->second;
  };

  for (size_t i = 0; i < graph.nodes.size(); ++i) {
    const ValidatedNode& vn = graph.nodes[i];
    if (vn.config == nullptr || vn.entry == nullptr) {
      return InternalError("validated graph node " + std::to_string(i) +
                           " has no config or type entry");
    }
    PlanNode pn;
    pn.vn = &vn;
    pn.name = vn.config->name;
    pn.type = vn.entry->contract.type;
    pn.label = NodeLabel(pn.name, pn.type);
    pn.role = vn.entry->contract.Role();
    pn.parallel = vn.entry->contract.concurrency == Concurrency::kParallel &&
                  pn.role != NodeRole::kSource;
    pn.drop_tick = vn.config->on_error == OnError::kDropTick;
    pn.ports = MakePortTable(vn.entry->contract, vn.config->inputs,
                             vn.config->outputs, stream_id);
    for (const auto& [port, stream] : vn.config->inputs) {
      if (stream_id(stream) < 0) {
        return FailedPreconditionError(pn.label + ": input port " + port +
                                       ": no node produces stream '" + stream +
                                       "'");
      }
    }
    for (const PortTable::In& in : pn.ports.inputs) {
      if (in.stream < 0) continue;
      const bool side = plan->stream_is_side[in.stream];
      if (side != (in.kind == PortKind::kSide)) {
        return FailedPreconditionError(
            pn.label + ": input port " + in.name + " is a " +
            (in.kind == PortKind::kSide ? "side" : "stream") +
            " port but stream '" + plan->streams[in.stream] + "' is a " +
            (side ? "side value" : "stream"));
      }
      const int producer = plan->stream_producer[in.stream];
      if (side) {
        AddUnique(&pn.side_preds, producer);
      } else if (in.collect || pn.role == NodeRole::kCollector) {
        plan->stream_collected[in.stream] = true;
      } else {
        AddUnique(&pn.stream_preds, producer);
      }
    }
    switch (pn.role) {
      case NodeRole::kSource:
      case NodeRole::kStream:
        pn.phase = Phase::kStream;
        break;
      case NodeRole::kCollector:
        pn.phase = Phase::kAfter;
        break;
      case NodeRole::kSide:
        pn.phase = Phase::kBefore;
        for (int p : pn.side_preds) {
          if (plan->nodes[p].phase != Phase::kBefore) pn.phase = Phase::kAfter;
        }
        break;
    }
    for (int p : pn.side_preds) {
      if (p >= static_cast<int>(i)) {
        return InternalError(pn.label +
                             ": graph nodes are not in "
                             "topological order");
      }
      if (pn.phase == Phase::kStream && plan->nodes[p].phase == Phase::kAfter) {
        return FailedPreconditionError(
            pn.label + ": a side input comes from " + plan->nodes[p].label +
            ", which runs only after the streams ended");
      }
    }
    plan->nodes.push_back(std::move(pn));
  }
  for (size_t i = 0; i < plan->nodes.size(); ++i) {
    for (int p : plan->nodes[i].stream_preds) {
      plan->nodes[p].stream_succs.push_back(static_cast<int>(i));
    }
  }
  return Status::Ok();
}

void RunState::RecordCall(int node, int64_t tick, const char* call,
                          std::chrono::steady_clock::time_point begin,
                          std::chrono::steady_clock::time_point end,
                          CallContext* ctx, int64_t packets_in) {
  NodeAccum& a = accum[node];
  std::lock_guard<std::mutex> lock(a.lock.mu);
  if (std::string_view(call) == "Process") {
    ++a.calls;
    a.durations.Add(std::chrono::duration<double>(end - begin).count());
    a.packets_in += packets_in;
  }
  a.packets_out += ctx->packets_out();
  for (const auto& [name, value] : ctx->counters()) a.counters[name] += value;
  if (trace) {
    trace->Add({plan.nodes[node].name, call, tick, CurrentThreadIndex(),
                SinceStartUs(begin), SinceStartUs(end) - SinceStartUs(begin)});
  }
}

Status RunState::SetSide(int node, int out, Packet packet) {
  const PortTable::Out& port = plan.nodes[node].ports.outputs[out];
  if (port.stream < 0) return Status::Ok();  // nobody consumes it
  std::lock_guard<std::mutex> lock(mu);
  if (!side_values[port.stream].IsEmpty()) {
    return AlreadyExistsError("side value '" + plan.streams[port.stream] +
                              "' was already set (side outputs are set "
                              "once per run)");
  }
  side_values[port.stream] = std::move(packet);
  return Status::Ok();
}

void RunState::RaiseExpectedTicks(int64_t total) {
  int64_t current = expected_ticks.load();
  while (total > current &&
         !expected_ticks.compare_exchange_weak(current, total)) {
  }
}

void RunState::SetStatus(int node, const std::string& text) {
  // One line: a newline would break the progress line and the report's
  // one-entry-per-status reading.
  std::string line = text.substr(0, text.find_first_of("\r\n"));
  const double at_s = SinceStartUs(std::chrono::steady_clock::now()) * 1e-6;
  {
    NodeAccum& a = accum[node];
    std::lock_guard<std::mutex> lock(a.lock.mu);
    if (static_cast<int>(a.status.size()) < kMaxStatusEntries) {
      a.status.push_back({at_s, line});
    } else {
      ++a.status_dropped;
    }
  }
  if (progress) progress->SetStatus(plan.nodes[node].name + ": " + line);
}

Status SideSink::EmitSide(int out, Packet packet) {
  return state_->SetSide(node_, out, std::move(packet));
}
void SideSink::SetExpectedTicks(int64_t total) {
  state_->RaiseExpectedTicks(total);
}
void SideSink::SetStatus(const std::string& text) {
  state_->SetStatus(node_, text);
}

std::vector<const Packet*> RunState::SideInputPointers(int node) const {
  const std::vector<Packet>& sides = side_inputs[node];
  std::vector<const Packet*> ptrs(sides.size(), nullptr);
  for (size_t k = 0; k < sides.size(); ++k) {
    if (!sides[k].IsEmpty()) ptrs[k] = &sides[k];
  }
  return ptrs;
}

Status RunState::Open(int i) {
  const PlanNode& pn = plan.nodes[i];
  {
    std::lock_guard<std::mutex> lock(mu);
    std::vector<Packet>& sides = side_inputs[i];
    sides.assign(pn.ports.inputs.size(), Packet());
    for (size_t k = 0; k < pn.ports.inputs.size(); ++k) {
      const PortTable::In& in = pn.ports.inputs[k];
      if (in.kind != PortKind::kSide || in.stream < 0) continue;
      sides[k] = side_values[in.stream];
      if (sides[k].IsEmpty() && !in.optional) {
        return FailedPreconditionError(
            pn.label + ": side input " + in.name + " (side value '" +
            plan.streams[in.stream] + "' of " +
            plan.nodes[plan.stream_producer[in.stream]].label +
            ") was never set: side outputs read by stream nodes must be "
            "emitted in Process of a side node or in Open");
      }
    }
  }
  Status status = GuardedCall(pn.label, kSideTick, "create", [&]() {
    if (!pn.vn->entry->factory) return InternalError("type has no factory");
    instances[i] = pn.vn->entry->factory();
    if (!instances[i]) return InternalError("factory returned null");
    return Status::Ok();
  });
  if (!status.ok()) return status;
  std::vector<const Packet*> ptrs = SideInputPointers(i);
  SideSink sink(this, i);
  CallContext ctx(pn.vn->params, pn.name, pn.ports, kSideTick, 0.0, ptrs.data(),
                  nullptr, &sink);
  ctx.set_streams_allowed(false);
  auto begin = std::chrono::steady_clock::now();
  status = GuardedCall(pn.label, kSideTick, "Open",
                       [&]() { return instances[i]->Open(ctx); });
  RecordCall(i, kSideTick, "Open", begin, std::chrono::steady_clock::now(),
             &ctx, 0);
  if (status.IsStop()) {
    status = AddCallContext(InternalError("Open returned Stop"), pn.label,
                            kSideTick, "Open");
  }
  if (status.ok()) {
    std::lock_guard<std::mutex> lock(mu);
    opened[i] = true;
  }
  return status;
}

Status RunState::Close(int i, bool run_failed) {
  const PlanNode& pn = plan.nodes[i];
  std::vector<const Packet*> ptrs = SideInputPointers(i);
  SideSink sink(this, i);
  CallContext ctx(pn.vn->params, pn.name, pn.ports, kSideTick, 0.0, ptrs.data(),
                  nullptr, &sink);
  ctx.set_streams_allowed(false);
  ctx.set_run_failed(run_failed);
  auto begin = std::chrono::steady_clock::now();
  Status status = GuardedCall(pn.label, kSideTick, "Close",
                              [&]() { return instances[i]->Close(ctx); });
  RecordCall(i, kSideTick, "Close", begin, std::chrono::steady_clock::now(),
             &ctx, 0);
  return status.IsStop() ? Status::Ok() : status;
}

}  // namespace rir::internal
