#include "engine/runtime/graph_dataflow.h"

#include <algorithm>
#include <map>
#include <set>
#include <string>

namespace rir {
namespace {

struct Output {
  int node = -1;
  const PortSpec* spec = nullptr;
};

class DataflowChecker {
 public:
  DataflowChecker(const GraphConfig& config,
                  const std::vector<const NodeTypeEntry*>& entries,
                  Diagnostics* diags)
      : config_(config), entries_(entries), diags_(diags) {
    for (size_t i = 0; i < config_.nodes.size(); ++i) {
      const NodeConfig& node = config_.nodes[i];
      for (const auto& [port, stream] : node.outputs) {
        const PortSpec* spec =
            entries_[i] ? entries_[i]->contract.FindOutput(port) : nullptr;
        producers_.emplace(stream, Output{static_cast<int>(i), spec});
      }
    }
    roots_.resize(config_.nodes.size());
    done_.assign(config_.nodes.size(), false);
  }

  void Run() {
    for (size_t i = 0; i < config_.nodes.size(); ++i) {
      if (entries_[i] == nullptr) continue;
      const NodeConfig& node = config_.nodes[i];
      for (const auto& [port, stream] : node.inputs) {
        const PortSpec* spec = entries_[i]->contract.FindInput(port);
        auto producer = producers_.find(stream);
        if (spec == nullptr || producer == producers_.end()) continue;
        CheckArtifacts(static_cast<int>(i), port, *spec, producer->second);
        CheckLineage(static_cast<int>(i), port, *spec, producer->second);
      }
    }
  }

 private:
  std::string Context(int i) const {
    const NodeConfig& node = config_.nodes[i];
    return "node '" + node.name + "' (" + node.type + ")";
  }

  static std::string Join(const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
    return out.empty() ? "none" : out;
  }

  std::string Names(const std::set<int>& nodes) const {
    std::vector<std::string> names;
    for (int n : nodes) names.push_back("'" + config_.nodes[n].name + "'");
    return Join(names);
  }

  // The root nodes (no connected input) that node `n` descends from; `n`
  // itself when it is one.
  const std::set<int>& Roots(int n) {
    if (done_[n]) return roots_[n];
    done_[n] = true;  // the graph is acyclic: no re-entry
    std::set<int> out;
    for (const auto& [port, stream] : config_.nodes[n].inputs) {
      auto producer = producers_.find(stream);
      if (producer == producers_.end()) continue;
      const std::set<int>& up = Roots(producer->second.node);
      out.insert(up.begin(), up.end());
    }
    if (out.empty()) out.insert(n);
    roots_[n] = std::move(out);
    return roots_[n];
  }

  void CheckArtifacts(int i, const std::string& port, const PortSpec& spec,
                      const Output& from) {
    if (spec.artifacts.empty() || from.spec == nullptr) return;
    std::vector<std::string> missing;
    for (const std::string& kind : spec.artifacts) {
      const std::vector<std::string>& has = from.spec->artifacts;
      if (std::find(has.begin(), has.end(), kind) == has.end()) {
        missing.push_back(kind);
      }
    }
    if (missing.empty()) return;
    diags_->Add(
        config_.nodes[i].input_locations.at(port),
        Context(i) + ": input " + port + " needs artifact records of kind " +
            Join(spec.artifacts) + ", but '" + config_.nodes[from.node].name +
            "'." + from.spec->name + " lists only " +
            Join(from.spec->artifacts) + " (missing: " + Join(missing) + ")");
  }

  void CheckLineage(int i, const std::string& port, const PortSpec& spec,
                    const Output& from) {
    if (spec.same_source_as.empty()) return;
    const NodeConfig& node = config_.nodes[i];
    auto other = node.inputs.find(spec.same_source_as);
    if (other == node.inputs.end()) return;  // unconnected: reported or fine
    auto reference = producers_.find(other->second);
    if (reference == producers_.end()) return;
    const std::set<int>& want = Roots(reference->second.node);
    const std::set<int>& have = Roots(from.node);
    if (std::includes(have.begin(), have.end(), want.begin(), want.end())) {
      return;
    }
    diags_->Add(node.input_locations.at(port),
                Context(i) + ": input " + port + " (from '" +
                    config_.nodes[from.node].name + "') descends from " +
                    Names(have) + ", but " + spec.same_source_as +
                    " comes from " + Names(want) +
                    ": the node would combine values of different sources; "
                    "derive " +
                    port + " from the source of " + spec.same_source_as);
  }

  const GraphConfig& config_;
  const std::vector<const NodeTypeEntry*>& entries_;
  Diagnostics* diags_;
  std::map<std::string, Output> producers_;
  std::vector<std::set<int>> roots_;
  std::vector<bool> done_;
};

}  // namespace

void CheckDataflow(const GraphConfig& config,
                   const std::vector<const NodeTypeEntry*>& entries,
                   Diagnostics* diags) {
  DataflowChecker(config, entries, diags).Run();
}

}  // namespace rir
