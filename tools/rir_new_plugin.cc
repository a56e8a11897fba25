// rir new-plugin: scaffolds plugins/<domain>/ with one working node, its
// NodeRunner test and a README, or adds a node to an existing domain folder
// without overwriting any file.

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/runtime/report.h"
#include "tools/cli_util.h"
#include "tools/commands.h"
#include "tools/templates/plugin_templates.h"

namespace rir::cli {
namespace {

namespace fs = std::filesystem;

// The domain becomes a C++ namespace (rir::<domain>): keywords cannot be.
const std::set<std::string>& CppKeywords() {
  static const std::set<std::string> kKeywords = {
      "alignas",  "alignof",  "and",       "asm",      "auto",     "bool",
      "break",    "case",     "catch",     "char",     "class",    "const",
      "continue", "default",  "delete",    "do",       "double",   "else",
      "enum",     "explicit", "export",    "extern",   "false",    "float",
      "for",      "friend",   "goto",      "if",       "inline",   "int",
      "long",     "mutable",  "namespace", "new",      "not",      "operator",
      "or",       "private",  "protected", "public",   "register", "return",
      "short",    "signed",   "sizeof",    "static",   "struct",   "switch",
      "template", "this",     "throw",     "true",     "try",      "typedef",
      "typeid",   "typename", "union",     "unsigned", "using",    "virtual",
      "void",     "volatile", "while",     "xor"};
  return kKeywords;
}

std::string SnakeCase(const std::string& camel) {
  std::string out;
  for (size_t i = 0; i < camel.size(); ++i) {
    const char ch = camel[i];
    if (std::isupper(static_cast<unsigned char>(ch))) {
      const bool after_lower =
          i > 0 && !std::isupper(static_cast<unsigned char>(camel[i - 1]));
      const bool before_lower =
          i + 1 < camel.size() &&
          std::islower(static_cast<unsigned char>(camel[i + 1])) && i > 0;
      if (after_lower || before_lower) out += '_';
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    } else {
      out += ch;
    }
  }
  return out;
}

std::string Fill(std::string text, const std::string& domain,
                 const std::string& name, const std::string& file) {
  const std::pair<std::string, std::string> subs[] = {
      {"@DOMAIN@", domain}, {"@NAME@", name}, {"@FILE@", file}};
  for (const auto& [key, value] : subs) {
    for (size_t at = text.find(key); at != std::string::npos;
         at = text.find(key, at + value.size())) {
      text.replace(at, key.size(), value);
    }
  }
  return text;
}

bool ReadText(const fs::path& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  *text = buffer.str();
  return true;
}

// Inserts `line` before the line holding `marker`; else before the last line
// holding `fallback`. False when neither is found.
bool InsertBefore(std::string* text, const std::string& marker,
                  const std::string& fallback, const std::string& line) {
  size_t at = text->find(marker);
  if (at == std::string::npos && !fallback.empty()) at = text->rfind(fallback);
  if (at == std::string::npos) return false;
  const size_t line_start = text->rfind('\n', at);
  text->insert(line_start == std::string::npos ? 0 : line_start + 1, line);
  return true;
}

struct PlannedFile {
  fs::path path;
  std::string contents;
  bool is_new = true;
};

}  // namespace

int CmdNewPlugin(int argc, char** argv) {
  std::vector<std::string> what;
  std::string root = RIR_SOURCE_DIR;
  ArgParser parser(
      "new-plugin", "new-plugin DOMAIN/NAME [--root DIR]",
      "Creates DIR/plugins/DOMAIN/ with CMakeLists.txt (rir_plugin), "
      "plugin.cc\n"
      "(the entry points), DOMAIN_nodes.h (registration functions), the node\n"
      "NAME in name.cc (contract comment block, a working example body),\n"
      "name_test.cc (NodeRunner unit tests) and README.md. When the domain\n"
      "folder exists, adds only the node and its test, and inserts one\n"
      "declaration and one registration line; no file is ever overwritten.\n"
      "The result builds and passes its test without edits.");
  parser.Positionals("DOMAIN/NAME", 1, 1, &what,
                     "plugin domain (lower_case) and node class (CamelCase)");
  parser.Option("root", "DIR", &root,
                "project root holding plugins/ (default: the source tree)");
  parser.Epilog(
      "example:\n  rir new-plugin demo/Scale && cmake --build build && "
      "ctest --test-dir build -R plugin_demo_");
  if (auto code = parser.Parse(argc, argv)) return *code;

  const std::regex kDomain("[a-z][a-z0-9_]*"), kName("[A-Z][A-Za-z0-9]*");
  const size_t slash = what[0].find('/');
  const std::string domain = what[0].substr(0, slash);
  const std::string name =
      slash == std::string::npos ? "" : what[0].substr(slash + 1);
  if (slash == std::string::npos || !std::regex_match(domain, kDomain) ||
      !std::regex_match(name, kName) || CppKeywords().count(domain) > 0) {
    std::cerr << "rir new-plugin: '" << what[0]
              << "' is not DOMAIN/NAME with DOMAIN lower_case (not a C++ "
                 "keyword) and NAME CamelCase, e.g. demo/Scale\n";
    return kExitUsage;
  }
  const std::string file = SnakeCase(name);
  const fs::path dir = fs::path(root) / "plugins" / domain;
  const bool new_domain = !fs::exists(dir / "CMakeLists.txt");
  std::vector<PlannedFile> plan;
  std::vector<std::string> notes;
  auto add_new = [&](const std::string& base, const char* tpl) {
    plan.push_back({dir / base, Fill(tpl, domain, name, file), true});
  };

  add_new(file + ".cc", templates::kNodeCc);
  add_new(file + "_test.cc", templates::kNodeTest);
  const std::string decl = Fill(templates::kDecl, domain, name, file);
  const std::string reg = Fill(templates::kRegistration, domain, name, file);
  const fs::path header = dir / (domain + "_nodes.h");
  const fs::path plugin_cc = dir / "plugin.cc";
  if (new_domain) {
    add_new("CMakeLists.txt", templates::kCMakeLists);
    add_new("README.md", templates::kReadme);
    std::string h = Fill(templates::kNodesHeader, domain, name, file);
    std::string p = Fill(templates::kPluginCc, domain, name, file);
    InsertBefore(&h, templates::kDeclMarker, "", decl);
    InsertBefore(&p, templates::kRegisterMarker, "", reg);
    plan.push_back({header, h, true});
    plan.push_back({plugin_cc, p, true});
  } else {
    std::string h;
    if (!ReadText(header, &h)) {
      h = Fill(templates::kNodesHeader, domain, name, file);
      notes.push_back("created " + header.string() +
                      "; include it from plugin.cc");
      InsertBefore(&h, templates::kDeclMarker, "", decl);
      plan.push_back({header, h, true});
    } else if (h.find("Register" + name + "(") != std::string::npos) {
      std::cerr << "rir new-plugin: node " << what[0] << " already exists ("
                << header.string() << " declares Register" << name
                << "); nothing written\n";
      return kExitUsage;
    } else if (InsertBefore(&h, templates::kDeclMarker,
                            "}  // namespace rir::" + domain, decl)) {
      plan.push_back({header, h, false});
    } else {
      notes.push_back("add to " + header.string() + ": " + decl);
    }
    std::string p;
    if (ReadText(plugin_cc, &p) &&
        InsertBefore(&p, templates::kRegisterMarker,
                     "return rir::Status::Ok();", reg)) {
      plan.push_back({plugin_cc, p, false});
    } else {
      notes.push_back("register the node in the RIR_PLUGIN body: " + reg);
    }
    std::string cmake;
    if (ReadText(dir / "CMakeLists.txt", &cmake) &&
        cmake.find("GLOB") == std::string::npos) {
      notes.push_back("add " + file + ".cc to rir_plugin(" + domain +
                      " SOURCES ...) and a rir_test for " + file +
                      "_test.cc in " + (dir / "CMakeLists.txt").string());
    }
  }
  // Check everything before writing anything: a refused scaffold leaves the
  // tree as it was.
  for (const PlannedFile& f : plan) {
    if (f.is_new && fs::exists(f.path)) {
      std::cerr << "rir new-plugin: " << f.path.string()
                << " already exists; nothing written\n";
      return kExitUsage;
    }
  }
  for (const PlannedFile& f : plan) {
    const Status status = WriteFileAtomically(f.path.string(), f.contents);
    if (!status.ok()) {
      std::cerr << "rir new-plugin: " << status << "\n";
      return kExitRunFailed;
    }
    std::cout << (f.is_new ? "created " : "updated ") << f.path.string()
              << "\n";
  }
  for (const std::string& note : notes) std::cout << "TODO: " << note << "\n";
  std::cout << "next: rebuild (the plugin is librir_" << domain
            << ".so), then `rir describe " << what[0]
            << "` and `ctest -R plugin_" << domain << "_`\n";
  return kExitOk;
}

}  // namespace rir::cli
