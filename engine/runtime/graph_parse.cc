// Graph files: YAML -> GraphConfig.

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "engine/runtime/closest_name.h"
#include "engine/runtime/graph.h"
#include "engine/runtime/graph_substitute.h"
#include "engine/runtime/yaml_error.h"

namespace rir {

namespace {

class Parser {
 public:
  Parser(std::string file, Diagnostics* diags)
      : file_(std::move(file)), diags_(diags) {}

  SourceLocation Where(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    if (m.is_null()) return SourceLocation{file_, 0, 0};
    return SourceLocation{file_, m.line + 1, m.column + 1};
  }
  SourceLocation Where(const YAML::Mark& m) const {
    if (m.is_null()) return SourceLocation{file_, 0, 0};
    return SourceLocation{file_, m.line + 1, m.column + 1};
  }
  void Error(const YAML::Node& n, std::string message) {
    diags_->Add(Where(n), std::move(message));
  }

  // Unknown `key` among `known` in `context` ("the graph", "node 'sfm'").
  void UnknownKey(const YAML::Node& key_node, const std::string& context,
                  const std::vector<std::string>& known) {
    const std::string key = key_node.Scalar();
    std::string message = "unknown key '" + key + "' in " + context;
    const std::string closest = ClosestName(key, known);
    if (!closest.empty()) message += "; did you mean '" + closest + "'?";
    message += " (known keys: " + JoinNames(known) + ")";
    Error(key_node, message);
  }

  // True (with an error) when `key_node` was seen before in this map:
  // yaml-cpp keeps both entries and one would silently win.
  bool Repeated(std::set<std::string>* seen, const YAML::Node& key_node,
                const std::string& context) {
    if (seen->insert(key_node.Scalar()).second) return false;
    Error(key_node,
          "key '" + key_node.Scalar() + "' appears twice in " + context);
    return true;
  }

  // A scalar's text; false (with an error) for maps and sequences.
  bool Scalar(const YAML::Node& n, const std::string& what, std::string* out) {
    if (n.IsNull()) {
      *out = "";
      return true;
    }
    if (!n.IsScalar()) {
      Error(n, what + " must be a single value, not a " +
                   (n.IsMap() ? "map" : "list"));
      return false;
    }
    *out = n.Scalar();
    return true;
  }

  void Ports(const YAML::Node& map, const std::string& context,
             std::map<std::string, std::string>* ports,
             std::map<std::string, SourceLocation>* locations) {
    if (!map.IsMap()) {
      if (!map.IsNull()) Error(map, context + " must be a map PORT: stream");
      return;
    }
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string port = it->first.Scalar();
      std::string stream;
      if (!Scalar(it->second, context + " port " + port, &stream)) continue;
      if (stream.empty()) {
        Error(it->first, context + " port " + port + " names no stream");
        continue;
      }
      if (ports->count(port)) {
        Error(it->first, context + " port " + port + " is connected twice");
        continue;
      }
      (*ports)[port] = stream;
      (*locations)[port] = Where(it->first);
    }
  }

  void Params(const YAML::Node& map, const std::string& context,
              std::map<std::string, ParamSetting>* params) {
    if (!map.IsMap()) {
      if (!map.IsNull()) Error(map, context + ": params must be a map");
      return;
    }
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string name = it->first.Scalar();
      if (params->count(name)) {
        Error(it->first, context + ": parameter '" + name + "' is set twice");
        continue;
      }
      ParamSetting s;
      const YAML::Node v = it->second;  // a copy: it-> is a temporary
      if (v.IsScalar()) {
        s.raw_text = v.Scalar();
      } else if (v.IsMap()) {
        // No parameter type takes a map, so this needs no contract.
        YAML::Emitter e;
        e << YAML::Flow << v;
        Error(v, context + ": parameter " + name + " is a map (" + e.c_str() +
                     "); parameter values are single values (a number, "
                     "string or bool) or lists [a, b]");
        continue;
      } else if (!v.IsNull()) {
        // Lists keep their YAML text so that ParseParamValue sees what the
        // user wrote; whether the parameter takes a list is checked against
        // the node's contract (ResolveNodeParams).
        YAML::Emitter e;
        e << YAML::Flow << v;
        s.raw_text = e.c_str();
        s.written_as_list = true;
      }
      s.text = s.raw_text;
      s.where = Where(v.IsNull() ? it->first : v);
      (*params)[name] = std::move(s);
    }
  }

  NodeConfig Node(const YAML::Node& n, bool require_name) {
    NodeConfig node;
    node.where = Where(n);
    if (!n.IsMap()) {
      Error(n, "a node entry must be a map with keys name, type, ...");
      return node;
    }
    static const std::vector<std::string> kKeys = {
        "name", "type", "inputs", "outputs", "params", "on_error"};
    const bool has_name = static_cast<bool>(n["name"]);
    bool has_type = false;
    // An empty name would leave the node out of validation (which skips
    // what the parser reported) and so out of the run.
    if (has_name && Scalar(n["name"], "node name", &node.name) &&
        node.name.empty()) {
      // A null value's mark is where the next token starts: use the entry's.
      Error(n["name"].IsNull() ? n : n["name"], "node name is empty");
    }
    const std::string context =
        node.name.empty() ? "node entry" : "node '" + node.name + "'";
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.Scalar();
      const YAML::Node v = it->second;  // a copy: it-> is a temporary
      if (Repeated(&seen, it->first, context)) continue;
      if (key == "name") {
        continue;
      } else if (key == "type") {
        has_type = true;
        Scalar(v, context + ": type", &node.type);
        node.type_where = Where(v);
      } else if (key == "inputs") {
        Ports(v, context + ": input", &node.inputs, &node.input_locations);
      } else if (key == "outputs") {
        Ports(v, context + ": output", &node.outputs, &node.output_locations);
      } else if (key == "params") {
        Params(v, context, &node.params);
      } else if (key == "on_error") {
        std::string value;
        if (!Scalar(v, context + ": on_error", &value)) continue;
        if (value == "fail") {
          node.on_error = OnError::kFail;
        } else if (value == "drop_tick") {
          node.on_error = OnError::kDropTick;
        } else {
          Error(v, context + ": on_error = " + value +
                       " violates on_error in {fail, drop_tick}");
        }
      } else {
        UnknownKey(it->first, context, kKeys);
      }
    }
    if (!has_name && require_name) Error(n, "node entry has no 'name'");
    if (!has_type) {
      Error(n, context + " has no 'type'");
    } else if (node.type.empty() && !n["type"].IsMap() &&
               !n["type"].IsSequence()) {
      Error(n["type"], context + ": type is empty");
    } else if (node.name.empty() && !require_name) {
      node.name = node.type;
    }
    return node;
  }

  void Args(const YAML::Node& map, GraphConfig* config) {
    if (!map.IsMap()) {
      if (!map.IsNull()) Error(map, "args must be a map name: {default, doc}");
      return;
    }
    static const std::vector<std::string> kKeys = {"default", "doc"};
    std::set<std::string> seen_args;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (Repeated(&seen_args, it->first, "args")) continue;
      GraphArg arg;
      arg.name = it->first.Scalar();
      arg.where = Where(it->first);
      const YAML::Node v = it->second;  // a copy: it-> is a temporary
      if (arg.name.empty() ||
          arg.name.find_first_of(".=${}") != std::string::npos) {
        Error(it->first, "graph argument name '" + arg.name +
                             "' must be non-empty without . = $ { }");
        continue;
      }
      if (v.IsMap()) {
        std::set<std::string> seen;
        for (auto kv = v.begin(); kv != v.end(); ++kv) {
          const std::string key = kv->first.Scalar();
          const std::string what = "graph argument '" + arg.name + "'";
          if (Repeated(&seen, kv->first, what)) continue;
          if (key == "default") {
            Scalar(kv->second, what + ": default", &arg.value);
          } else if (key == "doc") {
            Scalar(kv->second, what + ": doc", &arg.doc);
          } else {
            UnknownKey(kv->first, what, kKeys);
          }
        }
      } else {
        // Shorthand "name: default".
        Scalar(v, "graph argument '" + arg.name + "'", &arg.value);
      }
      config->args[arg.name] = std::move(arg);
    }
  }

  void Graph(const YAML::Node& root, GraphConfig* config) {
    if (!root.IsMap()) {
      Error(root,
            "a graph file must be a YAML map with keys graph, "
            "description, plugins, args, nodes");
      return;
    }
    static const std::vector<std::string> kKeys = {"graph", "description",
                                                   "plugins", "args", "nodes"};
    bool has_nodes = false;
    std::set<std::string> seen;
    for (auto it = root.begin(); it != root.end(); ++it) {
      const std::string key = it->first.Scalar();
      const YAML::Node v = it->second;  // a copy: it-> is a temporary
      if (Repeated(&seen, it->first, "the graph")) continue;
      if (key == "graph") {
        Scalar(v, "graph", &config->name);
      } else if (key == "description") {
        Scalar(v, "description", &config->description);
      } else if (key == "plugins") {
        if (v.IsSequence()) {
          for (const YAML::Node& p : v) {
            std::string name;
            if (Scalar(p, "plugin name", &name))
              config->plugins.push_back(name);
          }
        } else {
          std::string name;
          if (Scalar(v, "plugins", &name) && !name.empty()) {
            config->plugins.push_back(name);
          }
        }
      } else if (key == "args") {
        Args(v, config);
      } else if (key == "nodes") {
        has_nodes = true;
        if (!v.IsSequence()) {
          Error(v, "nodes must be a list of node entries (- name: ...)");
          continue;
        }
        for (const YAML::Node& n : v) config->nodes.push_back(Node(n, true));
      } else {
        UnknownKey(it->first, "the graph", kKeys);
      }
    }
    if (!has_nodes) Error(root, "the graph has no 'nodes'");
  }

  Diagnostics* diags() { return diags_; }

 private:
  std::string file_;
  Diagnostics* diags_;
};

// YAML text -> node; false with the error in the parser's diagnostics.
bool LoadYaml(const std::string& text, Parser& parser, YAML::Node* root) {
  try {
    *root = YAML::Load(text);
    return true;
  } catch (const YAML::ParserException& e) {
    parser.diags()->Add(
        parser.Where(e.mark),
        std::string(IsYamlDepthLimit(e) ? "YAML error: "
                                        : "YAML syntax error: ") +
            YamlErrorText(e));
  } catch (const YAML::Exception& e) {
    parser.diags()->Add(parser.Where(YAML::Mark::null_mark()),
                        "YAML error: " + YamlErrorText(e));
  }
  return false;
}

}  // namespace

GraphConfig ParseGraphString(const std::string& yaml_text,
                             const std::string& file_name, Diagnostics* diags) {
  GraphConfig config;
  config.file = file_name;
  Parser parser(file_name, diags);
  YAML::Node root;
  if (!LoadYaml(yaml_text, parser, &root)) return config;
  if (root.IsNull()) {
    diags->Add(SourceLocation{file_name, 0, 0}, "the graph file is empty");
    return config;
  }
  parser.Graph(root, &config);
  SubstituteParams(&config, /*only_command_line=*/false, diags);
  return config;
}

GraphConfig ParseGraphFile(const std::string& path, Diagnostics* diags) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    diags->Add(SourceLocation{path, 0, 0},
               "cannot open the graph file (does it exist and is it "
               "readable?)");
    GraphConfig config;
    config.file = path;
    return config;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParseGraphString(text.str(), path, diags);
}

NodeConfig ParseNodeString(const std::string& yaml_text,
                           const std::string& file_name, Diagnostics* diags) {
  Parser parser(file_name, diags);
  YAML::Node root;
  if (!LoadYaml(yaml_text, parser, &root)) return NodeConfig();
  NodeConfig node = parser.Node(root, /*require_name=*/false);
  GraphConfig holder;  // no args: any ${x} is an error
  holder.nodes.push_back(std::move(node));
  SubstituteParams(&holder, /*only_command_line=*/false, diags);
  return std::move(holder.nodes.front());
}

}  // namespace rir
