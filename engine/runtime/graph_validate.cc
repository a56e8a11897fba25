// ValidateGraph: every check that can be made before a graph runs.

#include <algorithm>
#include <deque>
#include <set>
#include <utility>

#include "engine/runtime/closest_name.h"
#include "engine/runtime/graph.h"
#include "engine/runtime/graph_cycles.h"
#include "engine/runtime/graph_dataflow.h"

namespace rir {

namespace {

std::string PortNames(const std::vector<PortSpec>& ports) {
  std::vector<std::string> names;
  for (const PortSpec& p : ports) names.push_back(p.name);
  return JoinNames(names);
}

std::string Describe(const PortSpec& p) {
  return std::string(p.kind == PortKind::kStream ? "stream" : "side") +
         " port of " + TypeRegistry::Global().Describe(p.type_key);
}

struct Producer {
  int node = -1;
  std::string port;
  const PortSpec* spec = nullptr;  // null when the node type is unknown
  SourceLocation where;
};

class Validator {
 public:
  Validator(const GraphConfig& config, const NodeRegistry& registry,
            Diagnostics* diags)
      : config_(config), registry_(registry), diags_(diags) {}

  ValidatedGraph Run() {
    const int n = static_cast<int>(config_.nodes.size());
    entries_.assign(n, nullptr);
    params_.resize(n);
    for (int i = 0; i < n; ++i) CheckNode(i);
    for (int i = 0; i < n; ++i) CollectProducers(i);
    edges_.assign(n, {});
    for (int i = 0; i < n; ++i) CheckInputs(i);
    std::vector<int> order = TopologicalOrder(edges_);
    if (static_cast<int>(order.size()) < n) {
      ReportCycles();
    } else {
      CheckLateSideInputs(order);
      CheckDataflow(config_, entries_, diags_);
    }
    return Build(order);
  }

 private:
  std::string Context(int i) const {
    const NodeConfig& node = config_.nodes[i];
    return "node '" + node.name + "'" +
           (entries_[i] ? " (" + node.type + ")" : "");
  }

  void CheckNode(int i) {
    const NodeConfig& node = config_.nodes[i];
    if (node.name.empty() || node.type.empty()) return;  // parse reported it
    auto [first, inserted] = first_by_name_.emplace(node.name, i);
    if (!inserted) {
      const NodeConfig& other = config_.nodes[first->second];
      diags_->Add(node.where, "duplicate node name '" + node.name +
                                  "' (first defined at " +
                                  other.where.ToString() + ")");
    }
    const NodeTypeEntry* entry = registry_.Find(node.type);
    if (entry == nullptr) {
      std::string message =
          "node '" + node.name + "': unknown node type '" + node.type + "'";
      const std::string closest = registry_.ClosestName(node.type);
      if (!closest.empty()) message += "; did you mean '" + closest + "'?";
      const std::vector<std::string> types = registry_.TypeNames();
      message += types.empty() ? " (no node types are loaded: check 'plugins')"
                               : " (loaded types: " + JoinNames(types) + ")";
      diags_->Add(node.type_where, message);
      return;
    }
    entries_[i] = entry;
    const NodeContract& c = entry->contract;
    CheckPortNames(i, node.inputs, node.input_locations, c.inputs, "input");
    CheckPortNames(i, node.outputs, node.output_locations, c.outputs, "output");
    for (const PortSpec& p : c.inputs) {
      if (p.optional || node.inputs.count(p.name)) continue;
      diags_->Add(node.where, Context(i) + ": required input port " + p.name +
                                  " (" + Describe(p) + ") is not connected");
    }
    params_[i] = ResolveNodeParams(node, c, config_.file, diags_);
  }

  void CheckPortNames(int i, const std::map<std::string, std::string>& used,
                      const std::map<std::string, SourceLocation>& where,
                      const std::vector<PortSpec>& ports, const char* what) {
    std::vector<std::string> names;
    for (const PortSpec& p : ports) names.push_back(p.name);
    for (const auto& [port, stream] : used) {
      if (std::find(names.begin(), names.end(), port) != names.end()) continue;
      std::string message = Context(i) + " has no " + what + " port " + port;
      const std::string closest = ClosestName(port, names);
      if (!closest.empty()) message += "; did you mean " + closest + "?";
      message +=
          std::string(" (its ") + what + " ports: " + PortNames(ports) + ")";
      diags_->Add(where.at(port), message);
    }
  }

  void CollectProducers(int i) {
    const NodeConfig& node = config_.nodes[i];
    if (node.name.empty() || node.type.empty()) return;
    for (const auto& [port, stream] : node.outputs) {
      const PortSpec* spec =
          entries_[i] ? entries_[i]->contract.FindOutput(port) : nullptr;
      // Unknown ports were reported; skip them so they do not also count.
      if (entries_[i] && spec == nullptr) continue;
      const SourceLocation& where = node.output_locations.at(port);
      auto it = producers_.find(stream);
      if (it != producers_.end()) {
        const Producer& first = it->second;
        diags_->Add(where, "stream '" + stream + "' has two producers: '" +
                               config_.nodes[first.node].name + "'." +
                               first.port + " (at " + first.where.ToString() +
                               ") and '" + node.name + "'." + port);
        continue;
      }
      producers_[stream] = Producer{i, port, spec, where};
    }
  }

  void CheckInputs(int i) {
    const NodeConfig& node = config_.nodes[i];
    if (node.name.empty() || node.type.empty()) return;
    for (const auto& [port, stream] : node.inputs) {
      const PortSpec* spec =
          entries_[i] ? entries_[i]->contract.FindInput(port) : nullptr;
      if (entries_[i] && spec == nullptr) continue;  // unknown port: reported
      const SourceLocation& where = node.input_locations.at(port);
      auto it = producers_.find(stream);
      if (it == producers_.end()) {
        std::vector<std::string> streams;
        for (const auto& [name, p] : producers_) streams.push_back(name);
        std::string message = Context(i) + ": input " + port +
                              " reads stream '" + stream +
                              "', which no node produces";
        const std::string closest = ClosestName(stream, streams);
        if (!closest.empty()) message += "; did you mean '" + closest + "'?";
        diags_->Add(where, message);
        continue;
      }
      const Producer& p = it->second;
      edges_[p.node].push_back(i);
      if (spec == nullptr || p.spec == nullptr) continue;
      const std::string from = "'" + config_.nodes[p.node].name + "'." + p.port;
      if (spec->kind != p.spec->kind) {
        diags_->Add(where, Context(i) + ": input " + port + " is a " +
                               Describe(*spec) + ", but stream '" + stream +
                               "' comes from " + from + ", a " +
                               Describe(*p.spec));
        continue;
      }
      if (spec->type_key != "*" && p.spec->type_key != "*" &&
          spec->type_key != p.spec->type_key) {
        const TypeRegistry& types = TypeRegistry::Global();
        diags_->Add(where, "type mismatch on stream '" + stream + "': " + from +
                               " produces " + types.Describe(p.spec->type_key) +
                               ", but '" + node.name + "'." + port +
                               " expects " + types.Describe(spec->type_key));
      }
    }
  }

  void ReportCycles() {
    for (const std::vector<int>& cycle : FindCycles(edges_)) {
      std::string path;
      for (int v : cycle) path += "'" + config_.nodes[v].name + "' -> ";
      path += "'" + config_.nodes[cycle.front()].name + "'";
      diags_->Add(
          config_.nodes[cycle.front()].where,
          "cycle: " + path + " (a node cannot depend on its own outputs)");
    }
  }

  // Side values made by a collector exist only after the streams ended;
  // so do side values computed from them. A source or stream node reading
  // one would wait for the end of the stream it is part of.
  void CheckLateSideInputs(const std::vector<int>& order) {
    std::map<std::string, std::string> late;  // stream -> collector name
    for (int i : order) {
      if (entries_[i] == nullptr) continue;
      const NodeContract& c = entries_[i]->contract;
      const NodeConfig& node = config_.nodes[i];
      const NodeRole role = c.Role();
      std::string late_origin;
      for (const auto& [port, stream] : node.inputs) {
        const PortSpec* spec = c.FindInput(port);
        auto it = late.find(stream);
        if (spec == nullptr || spec->kind != PortKind::kSide ||
            it == late.end()) {
          continue;
        }
        late_origin = it->second;
        if (role == NodeRole::kSource || role == NodeRole::kStream) {
          diags_->Add(node.input_locations.at(port),
                      Context(i) + " is a " + NodeRoleName(role) +
                          " node, but its side input " + port + " reads '" +
                          stream + "', which exists only after collector '" +
                          it->second +
                          "' ran at the end of the stream; a stream node's "
                          "side inputs must be ready before the first tick");
        }
      }
      if (role == NodeRole::kCollector) late_origin = node.name;
      if (late_origin.empty() || role == NodeRole::kSource ||
          role == NodeRole::kStream) {
        continue;
      }
      for (const auto& [port, stream] : node.outputs)
        late[stream] = late_origin;
    }
  }

  ValidatedGraph Build(const std::vector<int>& order) {
    ValidatedGraph g;
    g.config = &config_;
    std::vector<int> position(config_.nodes.size(), -1);
    for (int i : order) {
      if (entries_[i] == nullptr) continue;
      position[i] = static_cast<int>(g.nodes.size());
      g.nodes.push_back(
          ValidatedNode{&config_.nodes[i], entries_[i], params_[i]});
    }
    for (const auto& [stream, p] : producers_) {
      if (position[p.node] >= 0 && p.spec != nullptr) {
        g.producers[stream] = {position[p.node], p.port};
      }
    }
    return g;
  }

  const GraphConfig& config_;
  const NodeRegistry& registry_;
  Diagnostics* diags_;
  std::vector<const NodeTypeEntry*> entries_;
  std::vector<Params> params_;
  std::map<std::string, int> first_by_name_;
  std::map<std::string, Producer> producers_;
  std::vector<std::vector<int>> edges_;  // producer -> consumers
};

}  // namespace

ValidatedGraph ValidateGraph(const GraphConfig& config,
                             const NodeRegistry& registry, Diagnostics* diags) {
  return Validator(config, registry, diags).Run();
}

}  // namespace rir
