// rir describe: the contract of a node type, for humans (text) or for docs
// (Markdown tables).

#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/plugin_loader.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

std::string FormatNumber(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string PortFlags(const PortSpec& port) {
  std::string flags = port.kind == PortKind::kStream ? "stream" : "side";
  if (port.optional) flags += ", optional";
  if (port.collect) flags += ", collect";
  return flags;
}

std::string ParamRule(const ParamDef& def) {
  if (!def.choices.empty()) {
    std::string out = "one of";
    for (const std::string& c : def.choices) out += " " + c;
    return out;
  }
  const bool list = def.type == ParamType::kNumberList;
  const std::string what = list ? "each" : "value";
  if (def.min && def.max) {
    return "[" + FormatNumber(*def.min) + ", " + FormatNumber(*def.max) + "]" +
           (list ? " each" : "");
  }
  if (def.min) return what + " >= " + FormatNumber(*def.min);
  if (def.max) return what + " <= " + FormatNumber(*def.max);
  return "";
}

std::string DefaultText(const ParamDef& def) {
  if (def.required) return "(required)";
  return ParamValueToString(def.default_value);
}

void PrintText(const NodeTypeEntry& entry, std::ostream& out) {
  const NodeContract& c = entry.contract;
  out << c.type << "  [" << NodeRoleName(c.Role()) << ", "
      << (c.concurrency == Concurrency::kParallel ? "parallel" : "serial")
      << "]\n  " << c.doc << "\n";
  if (!entry.library.empty()) out << "  library: " << entry.library << "\n";
  auto ports = [&out](const char* title, const std::vector<PortSpec>& list) {
    out << "\n" << title << ":\n";
    if (list.empty()) out << "  (none)\n";
    for (const PortSpec& p : list) {
      out << "  " << std::left << std::setw(14) << p.name << " "
          << std::setw(24) << PortFlags(p) << " " << DescribeTypeKey(p.type_key)
          << "\n      " << p.doc << "\n";
    }
  };
  ports("inputs", c.inputs);
  ports("outputs", c.outputs);
  out << "\nparams:\n";
  if (c.params.defs().empty()) out << "  (none)\n";
  for (const ParamDef& d : c.params.defs()) {
    out << "  " << d.name << ": " << ParamTypeName(d.type) << " = "
        << DefaultText(d);
    const std::string rule = ParamRule(d);
    if (!rule.empty()) out << "  " << rule;
    if (!d.units.empty()) out << "  [" << d.units << "]";
    out << "\n      " << d.doc << "\n";
  }
}

// Pipes would break a Markdown table cell.
std::string Cell(std::string text) {
  std::string out;
  for (char ch : text)
    out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

void PrintMarkdown(const NodeTypeEntry& entry, std::ostream& out) {
  const NodeContract& c = entry.contract;
  out << "### `" << c.type << "`\n\n"
      << c.doc << " Role: " << NodeRoleName(c.Role()) << ", "
      << (c.concurrency == Concurrency::kParallel ? "parallel" : "serial")
      << ".\n\n| port | direction | kind | type | doc "
         "|\n|---|---|---|---|---|\n";
  for (const PortSpec& p : c.inputs) {
    out << "| `" << p.name << "` | in | " << PortFlags(p) << " | `"
        << p.type_key << "` | " << Cell(p.doc) << " |\n";
  }
  for (const PortSpec& p : c.outputs) {
    out << "| `" << p.name << "` | out | " << PortFlags(p) << " | `"
        << p.type_key << "` | " << Cell(p.doc) << " |\n";
  }
  if (c.params.defs().empty()) {
    out << "\nNo parameters.\n";
    return;
  }
  out << "\n| param | type | default | allowed | units | doc |\n"
         "|---|---|---|---|---|---|\n";
  for (const ParamDef& d : c.params.defs()) {
    out << "| `" << d.name << "` | " << ParamTypeName(d.type) << " | `"
        << Cell(DefaultText(d)) << "` | " << Cell(ParamRule(d)) << " | "
        << d.units << " | " << Cell(d.doc) << " |\n";
  }
}

}  // namespace

int CmdDescribe(int argc, char** argv) {
  std::vector<std::string> types;
  bool markdown = false;
  ArgParser parser(
      "describe", "describe TYPE... [--markdown]",
      "Prints the contract of node TYPE (domain/Name): its ports (kind,\n"
      "payload type, optional/collect, doc), its role and concurrency, and\n"
      "its parameters (type, default, range or choices, units, doc). The\n"
      "plugin of the domain is loaded by name, else every plugin found.");
  parser.Positionals("TYPE...", 1, -1, &types, "node types, e.g. core/Ticks");
  parser.Flag("markdown", &markdown, "print Markdown tables (for docs)");
  if (auto code = parser.Parse(argc, argv)) return *code;

  NodeRegistry& registry = NodeRegistry::Global();
  int code = kExitOk;
  for (size_t i = 0; i < types.size(); ++i) {
    const std::string& type = types[i];
    if (registry.Find(type) == nullptr) {
      // The domain's own plugin first: cheaper and its error is the useful
      // one; fall back to everything so misplaced types are still found.
      const std::string domain = type.substr(0, type.find('/'));
      if (!PluginLoader::Global().Load(domain, registry).ok()) {
        LoadAllPlugins();
      }
    }
    const NodeTypeEntry* entry = registry.Find(type);
    if (entry == nullptr) {
      std::cerr << "rir describe: unknown node type '" << type << "'";
      const std::string closest = registry.ClosestName(type);
      if (!closest.empty()) std::cerr << " (did you mean " << closest << "?)";
      std::cerr << "\n";
      code = kExitUsage;
      continue;
    }
    if (i > 0) std::cout << "\n";
    if (markdown) {
      PrintMarkdown(*entry, std::cout);
    } else {
      PrintText(*entry, std::cout);
    }
  }
  return code;
}

}  // namespace rir::cli
