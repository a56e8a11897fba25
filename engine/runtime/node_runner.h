#pragma once
// NodeRunner: runs one node alone, for unit tests of plugins.
//
//   rir::NodeRunner runner(R"(
//     type: demo/Scale
//     params: {factor: 3}
//   )");                                   // a node entry of a graph file
//   ASSERT_TRUE(runner.status().ok()) << runner.status();
//   runner.AddInput("IN", rir::Packet::Make(2.0, /*tick=*/0, 0.0));
//   runner.SetSide("RIG", rir::Packet::Make(rig));
//   ASSERT_TRUE(runner.Run().ok());
//   const auto& out = runner.Outputs("OUT");   // packets in tick order
//
// The node type must be registered in the given registry (by default the
// global one; load plugins first with PluginLoader::Global().Load(...)).
// Params are validated exactly as in a graph file. Run() calls Open, then
// Process per input tick (sources: until Stop or `max_source_ticks`;
// collectors: once with all inputs), then Close, all on the calling thread.
//
// Per tick the node sees what it would see in a graph: a stream node is
// called only for ticks where every connected required stream input has a
// packet; a port given no packets counts as unconnected. Errors (including
// exceptions) name node, tick and call as in a run. `node_yaml` may omit
// `name` (it defaults to the type).

#include <map>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/packet.h"
#include "engine/runtime/params.h"
#include "engine/runtime/status.h"

namespace rir {

class NodeRunner {
 public:
  explicit NodeRunner(const std::string& node_yaml,
                      const NodeRegistry& registry = NodeRegistry::Global());

  // Construction status: unknown type, bad YAML or bad params.
  const Status& status() const { return status_; }
  const Params& params() const { return params_; }

  // Stream input packet (its tick decides the order) or side input value.
  void AddInput(const std::string& port, Packet packet);
  void SetSide(const std::string& port, Packet packet);
  void set_max_source_ticks(int64_t n) { max_source_ticks_ = n; }

  Status Run();

  // Packets emitted on a stream or side output port, in emission order.
  const std::vector<Packet>& Outputs(const std::string& port) const;
  // Counters the node added via NodeContext::AddCounter.
  const std::map<std::string, double>& counters() const { return counters_; }
  // Texts the node passed to NodeContext::SetStatus, in call order.
  const std::vector<std::string>& statuses() const { return statuses_; }

 private:
  Status RunNode(Node* node, const NodeTypeEntry& entry);

  const NodeRegistry& registry_;
  Status status_;
  std::string type_;
  std::string name_;
  Params params_;
  std::map<std::string, std::vector<Packet>> inputs_;
  std::map<std::string, Packet> sides_;
  std::map<std::string, std::vector<Packet>> outputs_;
  std::map<std::string, double> counters_;
  std::vector<std::string> statuses_;
  int64_t max_source_ticks_ = 1000000;
};

}  // namespace rir
