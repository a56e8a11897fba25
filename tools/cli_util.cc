#include "tools/cli_util.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "engine/runtime/plugin_loader.h"
#include "engine/runtime/type_registry.h"

namespace rir::cli {

ArgParser::ArgParser(std::string command, std::string usage,
                     std::string summary)
    : command_(std::move(command)),
      usage_(std::move(usage)),
      summary_(std::move(summary)) {}

void ArgParser::Flag(const std::string& name, bool* value, std::string doc) {
  opts_.push_back({name, "", std::move(doc), value, nullptr, nullptr});
}

void ArgParser::Option(const std::string& name, const std::string& metavar,
                       std::string* value, std::string doc) {
  opts_.push_back({name, metavar, std::move(doc), nullptr, value, nullptr});
}

void ArgParser::Repeated(const std::string& name, const std::string& metavar,
                         std::vector<std::string>* values, std::string doc) {
  opts_.push_back({name, metavar, std::move(doc), nullptr, nullptr, values});
}

void ArgParser::Positionals(const std::string& metavar, int min, int max,
                            std::vector<std::string>* values, std::string doc) {
  pos_metavar_ = metavar;
  pos_doc_ = std::move(doc);
  pos_min_ = min;
  pos_max_ = max;
  positionals_ = values;
}

const ArgParser::Opt* ArgParser::FindOpt(const std::string& name) const {
  for (const Opt& o : opts_) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

int ArgParser::UsageError(const std::string& message) const {
  std::cerr << "rir " << command_ << ": " << message << "\n"
            << "usage: rir " << usage_ << "\n"
            << "(rir " << command_ << " --help for details)\n";
  return kExitUsage;
}

std::string ArgParser::Help() const {
  std::ostringstream out;
  out << "usage: rir " << usage_ << "\n\n" << summary_ << "\n";
  if (positionals_ != nullptr && !pos_doc_.empty()) {
    out << "\narguments:\n  " << pos_metavar_ << "\n      " << pos_doc_ << "\n";
  }
  out << "\noptions:\n  -h, --help\n      show this help and exit\n";
  for (const Opt& o : opts_) {
    out << "  --" << o.name;
    if (!o.metavar.empty()) out << " " << o.metavar;
    if (o.values != nullptr) out << "  (repeatable)";
    out << "\n      " << o.doc << "\n";
  }
  if (!epilog_.empty()) out << "\n" << epilog_ << "\n";
  return out.str();
}

std::optional<int> ArgParser::Parse(int argc, char** argv) {
  std::vector<std::string> positionals;
  bool only_positionals = false;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (only_positionals || arg.size() < 2 || arg[0] != '-') {
      positionals.push_back(arg);
      continue;
    }
    if (arg == "--") {
      only_positionals = true;
      continue;
    }
    if (arg == "-h" || arg == "--help") {
      std::cout << Help();
      return kExitOk;
    }
    if (arg.rfind("--", 0) != 0) return UsageError("unknown option " + arg);
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (size_t eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const Opt* opt = FindOpt(name);
    if (opt == nullptr) return UsageError("unknown option --" + name);
    if (opt->flag != nullptr) {
      if (inline_value) {
        return UsageError("option --" + name + " takes no value");
      }
      *opt->flag = true;
      continue;
    }
    std::string value;
    if (inline_value) {
      value = *inline_value;
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      return UsageError("option --" + name + " needs a value " + opt->metavar);
    }
    if (opt->value != nullptr) *opt->value = value;
    if (opt->values != nullptr) opt->values->push_back(value);
  }
  const int n = static_cast<int>(positionals.size());
  if (positionals_ == nullptr) {
    if (n > 0) return UsageError("unexpected argument " + positionals[0]);
    return std::nullopt;
  }
  if (n < pos_min_) return UsageError("missing " + pos_metavar_);
  if (pos_max_ >= 0 && n > pos_max_) {
    return UsageError("unexpected argument " + positionals[pos_max_]);
  }
  *positionals_ = std::move(positionals);
  return std::nullopt;
}

void LoadGraphPlugins(const GraphConfig& config, Diagnostics* diags) {
  // Line of every entry of `plugins:`; a file that does not parse here has
  // already produced a diagnostic in ParseGraphFile, so errors are ignored.
  std::map<std::string, SourceLocation> where;
  if (!config.file.empty()) {
    try {
      YAML::Node root = YAML::LoadFile(config.file);
      YAML::Node list = root["plugins"];
      for (size_t i = 0; list.IsSequence() && i < list.size(); ++i) {
        SourceLocation loc{config.file, list[i].Mark().line + 1,
                           list[i].Mark().column + 1};
        where.emplace(list[i].as<std::string>(""), loc);
      }
    } catch (const YAML::Exception&) {
    }
  }
  for (const std::string& name : config.plugins) {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load(name, NodeRegistry::Global());
    if (info.ok()) continue;
    SourceLocation loc{config.file, 0, 0};
    if (auto it = where.find(name); it != where.end()) loc = it->second;
    diags->Add(loc, "plugin '" + name + "': " + info.status().ToString());
  }
}

std::unique_ptr<LoadedGraph> LoadGraph(
    const std::string& path, const std::vector<std::string>& overrides,
    bool validate, std::ostream& err) {
  auto loaded = std::make_unique<LoadedGraph>();
  Diagnostics diags;
  if (!std::filesystem::is_regular_file(path)) {
    err << path << ": error: no such graph file\n";
    return nullptr;
  }
  loaded->config = ParseGraphFile(path, &diags);
  if (diags.empty()) ApplyOverrides(overrides, &loaded->config, &diags);
  if (diags.empty()) LoadGraphPlugins(loaded->config, &diags);
  if (diags.empty() && validate) {
    loaded->graph =
        ValidateGraph(loaded->config, NodeRegistry::Global(), &diags);
  }
  if (!diags.empty()) {
    const std::string text = diags.ToString();
    err << text;
    if (!text.empty() && text.back() != '\n') err << "\n";
    err << path << ": " << diags.items().size() << " error"
        << (diags.items().size() == 1 ? "" : "s") << "\n";
    return nullptr;
  }
  return loaded;
}

std::vector<std::pair<std::string, std::string>> FindPluginLibraries() {
  namespace fs = std::filesystem;
  std::map<std::string, std::string> found;
  for (const std::string& dir : PluginLoader::Global().SearchPath()) {
    std::error_code ec;
    if (dir.empty() || !fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      const std::string base = file.filename().string();
      const std::string prefix = "librir_", suffix = ".so";
      if (base.size() <= prefix.size() + suffix.size() ||
          base.rfind(prefix, 0) != 0 ||
          base.compare(base.size() - suffix.size(), suffix.size(), suffix) !=
              0) {
        continue;
      }
      std::string name = base.substr(
          prefix.size(), base.size() - prefix.size() - suffix.size());
      found.emplace(name, fs::absolute(file, ec).lexically_normal().string());
    }
  }
  return {found.begin(), found.end()};
}

std::vector<std::string> LoadAllPlugins() {
  std::vector<std::string> failures;
  for (const auto& [name, path] : FindPluginLibraries()) {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load(path, NodeRegistry::Global());
    if (!info.ok()) failures.push_back(path + ": " + info.status().ToString());
  }
  return failures;
}

std::string DescribeTypeKey(const std::string& key) {
  if (key == "*") return "* (any type)";
  return TypeRegistry::Global().Describe(key);
}

}  // namespace rir::cli
