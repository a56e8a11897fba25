#include "engine/runtime/output_check.h"

#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

namespace rir {
namespace {

namespace fs = std::filesystem;

std::string ErrnoText(int err) {
  return std::error_code(err, std::generic_category()).message();
}

// Creates and removes a file in `dir`: the one test of writability that
// also holds for root (who passes access(2)) and read-only mounts.
Status ProbeFolder(const fs::path& dir) {
  std::string name = (dir / ".rir-write-probe-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    return FailedPreconditionError("cannot create files in " + dir.string() +
                                   ": " + ErrnoText(errno));
  }
  ::close(fd);
  ::unlink(name.c_str());
  return Status::Ok();
}

}  // namespace

std::vector<OutputPath> GraphOutputPaths(const ValidatedGraph& graph) {
  std::vector<OutputPath> outputs;
  for (const ValidatedNode& node : graph.nodes) {
    if (node.entry == nullptr || node.config == nullptr) continue;
    for (const ParamDef& def : node.entry->contract.params.defs()) {
      if (def.type != ParamType::kPath || def.path_role == PathRole::kInput ||
          !node.params.Has(def.name)) {
        continue;
      }
      const std::string& path = node.params.GetString(def.name);
      if (path.empty()) continue;
      outputs.push_back({"node '" + node.config->name + "' param " + def.name,
                         path, def.path_role == PathRole::kOutputFolder});
    }
  }
  return outputs;
}

Status CheckOutputPath(const std::string& path, bool folder) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(path), ec).lexically_normal();
  if (ec) return FailedPreconditionError(ec.message());
  if (p.filename().empty() && p.has_parent_path()) p = p.parent_path();
  const fs::file_status st = fs::status(p, ec);
  if (st.type() != fs::file_type::not_found) {
    if (ec) return FailedPreconditionError(ec.message());
    if (folder && !fs::is_directory(st)) {
      return FailedPreconditionError("exists and is not a folder");
    }
    if (!folder && fs::is_directory(st)) {
      return FailedPreconditionError("is a folder, where a file is written");
    }
    if (folder) return ProbeFolder(p);
  }
  // The nearest existing ancestor gets the new folders (or the file).
  fs::path ancestor = p.parent_path();
  while (true) {
    const fs::file_status a = fs::status(ancestor, ec);
    if (a.type() != fs::file_type::not_found) {
      if (ec) {
        return FailedPreconditionError(ancestor.string() + ": " + ec.message());
      }
      if (!fs::is_directory(a)) {
        return FailedPreconditionError(ancestor.string() +
                                       " is a file, not a folder");
      }
      return ProbeFolder(ancestor);
    }
    if (!ancestor.has_parent_path() || ancestor.parent_path() == ancestor) {
      return FailedPreconditionError("no existing folder above it");
    }
    ancestor = ancestor.parent_path();
  }
}

Status CheckOutputPaths(const std::vector<OutputPath>& outputs) {
  std::string failures;
  for (const OutputPath& out : outputs) {
    if (out.path.empty()) continue;
    const Status s = CheckOutputPath(out.path, out.folder);
    if (s.ok()) continue;
    if (!failures.empty()) failures += "\n";
    failures += out.where + ": " + out.path + ": cannot write " +
                (out.folder ? "this folder" : "this file") + ": " + s.message();
  }
  if (failures.empty()) return Status::Ok();
  return FailedPreconditionError(failures);
}

}  // namespace rir
