// The run cache applied to a run plan: keys, decisions, reused values, the
// pruned plan; and the store after a node computed.

#include "engine/runtime/run_cache_plan.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include "engine/runtime/byte_codec.h"
#include "engine/runtime/report.h"
#include "engine/runtime/type_registry.h"

namespace rir::internal {

namespace {

namespace fs = std::filesystem;

bool IsOutputPath(const ParamDef& def) {
  return def.type == ParamType::kPath && def.path_role != PathRole::kInput;
}

// Exact form of a param value for a key: the variant's index, then the
// value (doubles by their bits). A double param set as an integer ("2")
// keys as the double it means.
void KeyParam(const ParamDef* def, const ParamValue& value, ByteWriter* w) {
  if (def != nullptr && def->type == ParamType::kDouble &&
      std::holds_alternative<int64_t>(value)) {
    w->U8(2);
    w->F64(static_cast<double>(std::get<int64_t>(value)));
    return;
  }
  w->U8(static_cast<uint8_t>(value.index()));
  std::visit(
      [w](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) {
          w->Bool(v);
        } else if constexpr (std::is_same_v<T, int64_t>) {
          w->I64(v);
        } else if constexpr (std::is_same_v<T, double>) {
          w->F64(v);
        } else if constexpr (std::is_same_v<T, std::string>) {
          w->Str(v);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          w->U64(v.size());
          for (double x : v) w->F64(x);
        } else {
          w->U64(v.size());
          for (const std::string& x : v) w->Str(x);
        }
      },
      value);
}

std::string CanonicalPath(const std::string& path) {
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? path : canonical.string();
}

class KeyMaker {
 public:
  explicit KeyMaker(const Plan& plan) : plan_(plan) {}

  std::string Key(int i, const std::vector<CacheNode>& done) {
    const PlanNode& pn = plan_.nodes[i];
    const NodeContract& contract = pn.vn->entry->contract;
    ByteWriter w;
    w.Str("rir run-cache key 1");
    w.Str(pn.type);
    w.I64(contract.version);
    w.Bool(pn.drop_tick);
    for (const auto& [name, value] : pn.vn->params.values()) {
      const ParamDef* def = contract.params.Find(name);
      w.Str(name);
      // An output path is part of the key by name, not by content: values
      // such as artifact records name the files they describe, so a value
      // computed for one output folder is not reused for another.
      if (def != nullptr && IsOutputPath(*def)) {
        const std::string& out = std::get<std::string>(value);
        w.Str(out.empty() ? out : CanonicalPath(out));
        continue;
      }
      if (def != nullptr && def->type == ParamType::kPath &&
          std::holds_alternative<std::string>(value) &&
          !std::get<std::string>(value).empty()) {
        const std::string path = CanonicalPath(std::get<std::string>(value));
        w.Str(path);
        w.Str(Fingerprint(path));
      } else {
        KeyParam(def, value, &w);
      }
    }
    for (const PortTable::In& in : pn.ports.inputs) {
      if (in.stream < 0) continue;
      const int producer = plan_.stream_producer[in.stream];
      w.Str(in.name);
      w.Str(done[producer].key);
      w.Str(ProducerPort(producer, in.stream));
    }
    return Sha256Hex(w.bytes());
  }

 private:
  std::string ProducerPort(int producer, int stream) const {
    for (const PortTable::Out& out : plan_.nodes[producer].ports.outputs) {
      if (out.stream == stream) return out.name;
    }
    return "?";
  }
  // Walks each folder once per run, however many nodes read it.
  const std::string& Fingerprint(const std::string& path) {
    auto it = fingerprints_.find(path);
    if (it == fingerprints_.end()) {
      it = fingerprints_.emplace(path, PathFingerprint(path)).first;
    }
    return it->second;
  }
  const Plan& plan_;
  std::map<std::string, std::string> fingerprints_;
};

// Why a cacheable node is not stored this run ("" = it is stored).
std::string WhyNotStored(const PlanNode& pn) {
  const NodeContract& contract = pn.vn->entry->contract;
  for (const ParamDef& def : contract.params.defs()) {
    if (def.type == ParamType::kPath &&
        def.path_role == PathRole::kOutputFolder &&
        !pn.vn->params.GetString(def.name).empty()) {
      return "not cached: it writes the folder of param " + def.name;
    }
  }
  for (const PortTable::Out& out : pn.ports.outputs) {
    if (out.kind != PortKind::kSide || out.stream < 0) continue;
    if (out.type_key != "*" && !TypeRegistry::Global().HasCodec(out.type_key)) {
      return "not cached: " + TypeRegistry::Global().Describe(out.type_key) +
             " (output " + out.name + ") has no byte codec";
    }
  }
  return "";
}

// Reads and decodes the entry of node `i`; on success sets its side values
// and restores its files. Returns "" or why the entry is not used.
std::string TryReuse(RunState* rs, int i, const std::string& key) {
  const PlanNode& pn = rs->plan.nodes[i];
  StatusOr<CacheEntry> entry = rs->cache->store.Read(key);
  if (!entry.ok()) {
    if (entry.status().code() == StatusCode::kNotFound) return "no entry";
    rs->cache->Log("cache: warning: " + entry.status().message() +
                   "; computing " + pn.name + " again");
    return "entry unreadable: " + entry.status().message();
  }
  std::vector<std::pair<int, Packet>> values;
  for (const PortTable::Out& out : pn.ports.outputs) {
    if (out.kind != PortKind::kSide || out.stream < 0) continue;
    const CacheEntry::Value* found = nullptr;
    for (const CacheEntry::Value& v : entry->values) {
      if (v.port == out.name) found = &v;
    }
    if (found == nullptr) return "the entry lacks output " + out.name;
    if (out.type_key != "*" && found->type_key != out.type_key) {
      return "output " + out.name + " was stored as " + found->type_key;
    }
    StatusOr<Packet> packet =
        TypeRegistry::Global().Decode(found->type_key, found->bytes);
    if (!packet.ok()) {
      rs->cache->Log("cache: warning: " + rs->cache->store.EntryPath(key) +
                     ": output " + out.name + ": " + packet.status().message() +
                     "; computing " + pn.name + " again");
      return "entry unreadable: " + packet.status().message();
    }
    values.emplace_back(out.stream, packet->At(kSideTick, found->timestamp_s));
  }
  std::vector<std::pair<std::string, const CacheEntry::File*>> files;
  for (const ParamDef& def : pn.vn->entry->contract.params.defs()) {
    if (def.type != ParamType::kPath ||
        def.path_role != PathRole::kOutputFile) {
      continue;
    }
    const std::string& path = pn.vn->params.GetString(def.name);
    if (path.empty()) continue;
    const CacheEntry::File* found = nullptr;
    for (const CacheEntry::File& f : entry->files) {
      if (f.param == def.name) found = &f;
    }
    if (found == nullptr) return "the entry lacks the file of " + def.name;
    if (found->present) files.emplace_back(path, found);
  }
  for (const auto& [path, file] : files) {
    Status written = WriteFileAtomically(path, file->bytes);
    if (!written.ok())
      return "cannot restore " + path + ": " + written.message();
  }
  for (auto& [stream, packet] : values) {
    rs->side_values[stream] = std::move(packet);
  }
  return "";
}

}  // namespace

const char* CacheDecisionName(CacheDecision decision) {
  switch (decision) {
    case CacheDecision::kComputed:
      return "computed";
    case CacheDecision::kReused:
      return "reused";
    case CacheDecision::kSkipped:
      return "skipped";
  }
  return "?";
}

void RunCacheState::Log(const std::string& line) {
  if (options.log == nullptr) return;
  std::lock_guard<std::mutex> lock(log_mu);
  std::fprintf(options.log, "%s\n", line.c_str());
  std::fflush(options.log);
}

Status PlanRunCache(const ValidatedGraph& graph, const RunCacheOptions& options,
                    RunState* rs) {
  (void)graph;
  Plan& plan = rs->plan;
  const int n = static_cast<int>(plan.nodes.size());
  rs->cache = std::make_shared<RunCacheState>(options);
  std::vector<CacheNode>& nodes = rs->cache->nodes;
  nodes.assign(n, CacheNode());
  KeyMaker keys(plan);
  for (int i = 0; i < n; ++i) nodes[i].key = keys.Key(i, nodes);

  // consumers[i]: (consumer, takes a side value?) for each wired input.
  std::vector<std::vector<std::pair<int, bool>>> consumers(n);
  for (int j = 0; j < n; ++j) {
    for (const PortTable::In& in : plan.nodes[j].ports.inputs) {
      if (in.stream < 0) continue;
      const int p = plan.stream_producer[in.stream];
      if (p < 0 || p >= j) return InternalError("plan is not topological");
      consumers[p].emplace_back(j, plan.stream_is_side[in.stream]);
    }
  }
  std::vector<bool> runs(n, false);
  for (int i = n - 1; i >= 0; --i) {
    PlanNode& pn = plan.nodes[i];
    CacheNode& cn = nodes[i];
    bool stream_needed = false, side_needed = false;
    for (const auto& [j, side] : consumers[i]) {
      if (runs[j]) (side ? side_needed : stream_needed) = true;
    }
    const bool cacheable = pn.vn->entry->contract.cacheable;
    if (consumers[i].empty() || stream_needed) {
      cn.decision = CacheDecision::kComputed;
    } else if (!side_needed) {
      cn.decision = CacheDecision::kSkipped;
      cn.note = "nothing that runs needs it";
    } else if (pn.role == NodeRole::kSource) {
      cn.decision = CacheDecision::kComputed;
      cn.note = "opened for its side values; its stream is not needed";
      pn.phase = Phase::kOpenOnly;
    } else if (cacheable && options.reuse) {
      const std::string why = TryReuse(rs, i, cn.key);
      cn.decision =
          why.empty() ? CacheDecision::kReused : CacheDecision::kComputed;
      cn.note = why;
    } else {
      cn.decision = CacheDecision::kComputed;
    }
    if (cn.decision == CacheDecision::kComputed && cacheable) {
      const std::string why = WhyNotStored(pn);
      cn.store = why.empty();
      if (!why.empty()) cn.note = why;
    }
    runs[i] = cn.decision == CacheDecision::kComputed;
    if (!runs[i]) pn.phase = Phase::kNotRun;
  }
  // Only what runs is waited for and collected.
  for (int i = 0; i < n; ++i) {
    std::vector<int>& succs = plan.nodes[i].stream_succs;
    std::vector<int> kept;
    for (int s : succs) {
      if (runs[s]) kept.push_back(s);
    }
    succs = std::move(kept);
  }
  std::fill(plan.stream_collected.begin(), plan.stream_collected.end(), false);
  for (int j = 0; j < n; ++j) {
    if (!runs[j]) continue;
    for (const PortTable::In& in : plan.nodes[j].ports.inputs) {
      if (in.stream < 0 || plan.stream_is_side[in.stream]) continue;
      if (in.collect || plan.nodes[j].role == NodeRole::kCollector) {
        plan.stream_collected[in.stream] = true;
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const CacheNode& cn = nodes[i];
    std::string line =
        "cache: " + plan.nodes[i].name + " " + CacheDecisionName(cn.decision);
    if (cn.decision == CacheDecision::kReused)
      line += " " + cn.key.substr(0, 16);
    if (cn.store) line += ", to be stored";
    if (!cn.note.empty()) line += " (" + cn.note + ")";
    rs->cache->Log(line);
  }
  return Status::Ok();
}

void StoreRunCache(RunState* rs, int i) {
  if (!rs->cache || !rs->cache->nodes[i].store) return;
  const PlanNode& pn = rs->plan.nodes[i];
  CacheNode& cn = rs->cache->nodes[i];
  CacheEntry entry;
  entry.key = cn.key;
  entry.node_type = pn.type;
  entry.node_name = pn.name;
  auto warn = [&](const std::string& what) {
    cn.note = "not stored: " + what;
    rs->cache->Log("cache: warning: " + pn.name + ": " + cn.note);
  };
  for (const PortTable::Out& out : pn.ports.outputs) {
    if (out.kind != PortKind::kSide || out.stream < 0) continue;
    Packet packet;
    {
      std::lock_guard<std::mutex> lock(rs->mu);
      packet = rs->side_values[out.stream];
    }
    if (packet.IsEmpty()) return warn("output " + out.name + " was not set");
    StatusOr<std::string> bytes = TypeRegistry::Global().Encode(packet);
    if (!bytes.ok()) return warn(bytes.status().message());
    entry.values.push_back({out.name, packet.type_key(), packet.timestamp_s(),
                            std::move(bytes).value()});
  }
  for (const ParamDef& def : pn.vn->entry->contract.params.defs()) {
    if (def.type != ParamType::kPath ||
        def.path_role != PathRole::kOutputFile) {
      continue;
    }
    const std::string& path = pn.vn->params.GetString(def.name);
    if (path.empty()) continue;
    CacheEntry::File file;
    file.param = def.name;
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::ostringstream buffer;
      buffer << in.rdbuf();
      if (in.bad()) return warn("cannot read " + path);
      file.present = true;
      file.bytes = buffer.str();
    }
    entry.files.push_back(std::move(file));
  }
  Status written = rs->cache->store.Write(entry);
  if (!written.ok()) return warn(written.message());
  // On a terminal the progress line is redrawn below the message.
  if (rs->progress) rs->progress->Finish();
  rs->cache->Log("cache: " + pn.name + " stored " + cn.key.substr(0, 16));
}

}  // namespace rir::internal
