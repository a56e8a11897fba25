// rir describe: the contract of a node type, for humans (text) or for docs
// (Markdown tables).

#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_text.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/runtime/report.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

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
      << ", version " << c.version << (c.cacheable ? ", cacheable" : "")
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

// The node's doc line, role and tables: what a README block holds.
void PrintMarkdownTables(const NodeTypeEntry& entry, std::ostream& out) {
  const NodeContract& c = entry.contract;
  out << c.doc << " Role: " << NodeRoleName(c.Role()) << ", "
      << (c.concurrency == Concurrency::kParallel ? "parallel" : "serial")
      << (c.cacheable ? "; its side outputs are cached (`rir run --resume`)"
                      : "")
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

void PrintMarkdown(const NodeTypeEntry& entry, std::ostream& out) {
  out << "### `" << entry.contract.type << "`\n\n";
  PrintMarkdownTables(entry, out);
}

// README blocks: the lines between `<!-- rir describe TYPE -->` and
// `<!-- end rir describe -->` are PrintMarkdownTables of TYPE.
constexpr char kBlockStart[] = "<!-- rir describe ";
constexpr char kBlockEnd[] = "<!-- end rir describe -->";

// `text` with every block regenerated; the types whose block changed are
// appended to `stale`. Errors name the file and line.
StatusOr<std::string> RegenerateBlocks(const std::string& path,
                                       const std::string& text,
                                       const NodeRegistry& registry,
                                       std::vector<std::string>* stale) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    out << line << "\n";
    if (line.rfind(kBlockStart, 0) != 0) continue;
    const size_t close = line.find(" -->", sizeof(kBlockStart) - 1);
    if (close == std::string::npos) {
      return InvalidArgumentError(path + ":" + std::to_string(line_no) +
                                  ": expected '" + kBlockStart + "TYPE -->'");
    }
    const std::string type =
        line.substr(sizeof(kBlockStart) - 1, close - (sizeof(kBlockStart) - 1));
    const NodeTypeEntry* entry = registry.Find(type);
    if (entry == nullptr) {
      return NotFoundError(path + ":" + std::to_string(line_no) +
                           ": unknown node type '" + type + "'");
    }
    const int start_line = line_no;
    std::string old_body;
    bool ended = false;
    while (std::getline(in, line)) {
      ++line_no;
      if (line == kBlockEnd) {
        ended = true;
        break;
      }
      old_body += line + "\n";
    }
    if (!ended) {
      return InvalidArgumentError(path + ":" + std::to_string(start_line) +
                                  ": the block of " + type + " has no '" +
                                  kBlockEnd + "' line");
    }
    std::ostringstream body;
    PrintMarkdownTables(*entry, body);
    if (body.str() != old_body) stale->push_back(type);
    out << body.str() << kBlockEnd << "\n";
  }
  return out.str();
}

// --update-readme / --check-readme.
int UpdateReadmes(const std::vector<std::string>& paths, bool check) {
  LoadAllPlugins();
  const NodeRegistry& registry = NodeRegistry::Global();
  std::string stale_list;
  for (const std::string& path : paths) {
    std::ifstream file(path, std::ios::binary);
    if (!file) {
      std::cerr << "rir describe: cannot read " << path << "\n";
      return kExitUsage;
    }
    std::ostringstream text;
    text << file.rdbuf();
    std::vector<std::string> stale;
    StatusOr<std::string> fresh =
        RegenerateBlocks(path, text.str(), registry, &stale);
    if (!fresh.ok()) {
      std::cerr << "rir describe: " << fresh.status() << "\n";
      return kExitUsage;
    }
    for (const std::string& type : stale) {
      stale_list += "  " + path + ": " + type + "\n";
    }
    if (!check && !stale.empty()) {
      Status written = WriteFileAtomically(path, *fresh);
      if (!written.ok()) {
        std::cerr << "rir describe: " << written << "\n";
        return kExitUsage;
      }
      std::cout << path << ": " << stale.size() << " table(s) updated\n";
    }
  }
  if (check && !stale_list.empty()) {
    std::string command = "rir describe --update-readme";
    for (const std::string& path : paths) command += " " + path;
    std::cerr << "rir describe --check-readme: stale node tables (the node "
                 "contracts changed):\n"
              << stale_list << "regenerate them with:\n  " << command << "\n";
    return 1;
  }
  return kExitOk;
}

}  // namespace

int CmdDescribe(int argc, char** argv) {
  std::vector<std::string> types;
  bool markdown = false, update_readme = false, check_readme = false;
  ArgParser parser(
      "describe",
      "describe TYPE... [--markdown] | describe --update-readme|--check-readme "
      "README...",
      "Prints the contract of node TYPE (domain/Name): its ports (kind,\n"
      "payload type, optional/collect, doc), its role and concurrency, and\n"
      "its parameters (type, default, range or choices, units, doc). The\n"
      "plugin of the domain is loaded by name, else every plugin found.\n"
      "With --update-readme the arguments are Markdown files: the lines\n"
      "between '<!-- rir describe TYPE -->' and '<!-- end rir describe -->'\n"
      "are rewritten with TYPE's tables (--markdown without the heading);\n"
      "--check-readme only reports stale blocks (exit 1) and the command\n"
      "that regenerates them.");
  parser.Positionals("TYPE...", 1, -1, &types,
                     "node types, e.g. core/Ticks (README files with "
                     "--update-readme/--check-readme)");
  parser.Flag("markdown", &markdown, "print Markdown tables (for docs)");
  parser.Flag("update-readme", &update_readme,
              "regenerate the node tables of the given README files");
  parser.Flag("check-readme", &check_readme,
              "exit 1 when a node table of the given README files is stale");
  if (auto code = parser.Parse(argc, argv)) return *code;
  if (update_readme || check_readme) return UpdateReadmes(types, check_readme);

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
