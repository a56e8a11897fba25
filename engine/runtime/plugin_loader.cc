#include "engine/runtime/plugin_loader.h"

#include <algorithm>
#include <boost/dll/shared_library.hpp>
#include <boost/filesystem.hpp>
#include <cstdlib>
#include <exception>
#include <set>
#include <sstream>
#include <utility>

namespace rir {
namespace {

namespace fs = boost::filesystem;

constexpr char kLibraryPrefix[] = "librir_";
constexpr char kLibrarySuffix[] = ".so";

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// "librir_sources.so" -> "sources"; other file names are kept as they are
// minus a ".so" suffix, so that any library given by path gets a name.
std::string PluginNameFromPath(const std::string& path) {
  std::string file = fs::path(path).filename().string();
  if (EndsWith(file, kLibrarySuffix)) {
    file.resize(file.size() - std::string(kLibrarySuffix).size());
  }
  if (file.rfind(kLibraryPrefix, 0) == 0) {
    file = file.substr(std::string(kLibraryPrefix).size());
  }
  return file;
}

std::string OrNull(const char* s) { return s ? s : "(null)"; }

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

Status Mismatch(const std::string& library_path, const std::string& field,
                const std::string& plugin_value,
                const std::string& host_value) {
  return FailedPreconditionError(
      "plugin library " + library_path + " was built with " + field + " = " +
      plugin_value + " but this host has " + field + " = " + host_value +
      "; rebuild the plugin with the same engine, compiler, libraries and "
      "build type");
}

// One registration of a library into one registry.
struct Registration {
  const NodeRegistry* registry = nullptr;
  PluginInfo info;  // header fields plus the types registered here
  Status status;
  bool superseded = false;  // the registry was gone; registered again
};

}  // namespace

// One mapped library. Never destroyed (the global loader is never
// destroyed), so the code of registered factories stays mapped for the
// whole process, also after a failed registration.
struct PluginLoader::Library {
  std::string path;
  boost::dll::shared_library library;
  PluginInfo header_info;  // name, path and header fields
  Status status;           // of loading and the header check
  std::vector<std::unique_ptr<Registration>> registrations;
};

namespace {

// True when `registry` still holds the types `reg` registered. Registries
// are compared by address, and a destroyed registry's address can be reused
// by a new one (tests do this); such a new registry lacks the types.
bool StillRegistered(const Registration& reg, const NodeRegistry& registry) {
  if (reg.info.node_types.empty()) return false;
  for (const std::string& type : reg.info.node_types) {
    const NodeTypeEntry* entry = registry.Find(type);
    if (entry == nullptr || entry->library != reg.info.path) return false;
  }
  return true;
}

// Maps the library and checks its header; the result goes to lib.status.
void OpenLibrary(const std::string& path, PluginInfo& info,
                 boost::dll::shared_library& library, Status& status) {
  auto fail = [&status](Status error) { status = std::move(error); };
  try {
    library.load(path, boost::dll::load_mode::rtld_now |
                           boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    return fail(InvalidArgumentError(
        "plugin library " + path + " is not a loadable library: " + e.what()));
  }
  if (!library.has(kPluginHeaderSymbol)) {
    return fail(NotFoundError(
        "plugin library " + path + " does not export the symbol " +
        kPluginHeaderSymbol +
        " (not a rir plugin, or its source lacks RIR_PLUGIN(...))"));
  }
  const RirPluginHeader* header = nullptr;
  try {
    header = library.get_alias<const RirPluginHeader*()>(kPluginHeaderSymbol)();
  } catch (const std::exception& e) {
    return fail(InternalError("plugin library " + path + ": " +
                              kPluginHeaderSymbol + " failed: " + e.what()));
  }
  if (header == nullptr) {
    return fail(FailedPreconditionError("plugin library " + path + ": " +
                                        kPluginHeaderSymbol +
                                        " returned a null header"));
  }
  Status check = CheckPluginHeader(*header, HostPluginHeader(), path);
  if (!check.ok()) return fail(check);
  info.abi_version = header->abi_version;
  info.engine_version = OrNull(header->engine_version);
  info.compiler = OrNull(header->compiler);
  info.stdlib_abi = OrNull(header->stdlib_abi);
  info.eigen_version = OrNull(header->eigen_version);
  info.opencv_version = OrNull(header->opencv_version);
  info.pcl_version = OrNull(header->pcl_version);
  info.ceres_version = OrNull(header->ceres_version);
  info.octomap_version = OrNull(header->octomap_version);
  info.build_type = OrNull(header->build_type);
  info.description = OrNull(header->description);
  if (!library.has(kPluginRegisterSymbol)) {
    return fail(NotFoundError(
        "plugin library " + path + " does not export the symbol " +
        kPluginRegisterSymbol + " (its source lacks RIR_PLUGIN(...))"));
  }
}

// Calls the registration function with the registry's current library set.
Status CallRegister(boost::dll::shared_library& library,
                    const std::string& path, NodeRegistry& registry) {
  auto& register_fn =
      library.get_alias<Status(NodeRegistry&)>(kPluginRegisterSymbol);
  Status registered;
  registry.SetCurrentLibrary(path);
  try {
    registered = register_fn(registry);
  } catch (const std::exception& e) {
    registered = InternalError(std::string("exception: ") + e.what());
  } catch (...) {
    registered = InternalError("unknown exception");
  }
  registry.SetCurrentLibrary("");
  if (!registered.ok()) {
    return registered.WithContext("plugin library " + path +
                                  ": registration failed");
  }
  return Status::Ok();
}

}  // namespace

PluginLoader& PluginLoader::Global() {
  // Leaked on purpose: unloading plugins at exit would run before the
  // registries that still hold their factories are destroyed.
  static PluginLoader* loader = new PluginLoader();
  return *loader;
}

std::vector<std::string> PluginLoader::SearchPath() const {
  std::vector<std::string> folders;
  auto add = [&folders](const std::string& folder) {
    if (folder.empty()) return;
    if (std::find(folders.begin(), folders.end(), folder) == folders.end()) {
      folders.push_back(folder);
    }
  };
  if (const char* env = std::getenv("RIR_PLUGIN_PATH")) {
    std::stringstream list(env);
    std::string folder;
    while (std::getline(list, folder, ':')) add(folder);
  }
#ifdef RIR_PLUGIN_BUILD_DIR
  add(RIR_PLUGIN_BUILD_DIR);
#endif
#ifdef RIR_PLUGIN_INSTALL_DIR
  add(RIR_PLUGIN_INSTALL_DIR);
#endif
  return folders;
}

StatusOr<std::string> PluginLoader::Find(const std::string& name) const {
  boost::system::error_code ec;
  if (name.find('/') != std::string::npos || EndsWith(name, kLibrarySuffix)) {
    if (!fs::is_regular_file(name, ec)) {
      return NotFoundError("plugin library " + name +
                           " does not exist or is not a regular file");
    }
    return fs::canonical(name, ec).string();
  }
  if (name.empty()) return InvalidArgumentError("empty plugin name");
  const std::string file = kLibraryPrefix + name + kLibrarySuffix;
  const std::vector<std::string> folders = SearchPath();
  for (const std::string& folder : folders) {
    const fs::path candidate = fs::path(folder) / file;
    if (fs::is_regular_file(candidate, ec)) {
      return fs::canonical(candidate, ec).string();
    }
  }
  std::string tried;
  for (const std::string& folder : folders) {
    tried += (tried.empty() ? "" : ", ") + folder;
  }
  return NotFoundError("plugin " + Quoted(name) + " not found: no " + file +
                       " in " + (tried.empty() ? "(no folders)" : tried) +
                       " (RIR_PLUGIN_PATH adds folders, colon-separated)");
}

StatusOr<const PluginInfo*> PluginLoader::Load(const std::string& name_or_path,
                                               NodeRegistry& registry) {
  RIR_ASSIGN_OR_RETURN(const std::string path, Find(name_or_path));
  std::lock_guard<std::mutex> lock(mu_);
  Library* lib = nullptr;
  for (const auto& existing : libraries_) {
    if (existing->path == path) lib = existing.get();
  }
  if (lib == nullptr) {
    auto record = std::make_unique<Library>();
    record->path = path;
    record->header_info.name = PluginNameFromPath(path);
    record->header_info.path = path;
    OpenLibrary(path, record->header_info, record->library, record->status);
    lib = record.get();
    libraries_.push_back(std::move(record));
  }
  if (!lib->status.ok()) return lib->status;

  for (const auto& reg : lib->registrations) {
    if (reg->superseded || reg->registry != &registry) continue;
    if (StillRegistered(*reg, registry)) {
      if (!reg->status.ok()) return reg->status;
      return &reg->info;
    }
    reg->superseded = true;
  }

  auto reg = std::make_unique<Registration>();
  reg->registry = &registry;
  reg->info = lib->header_info;
  reg->status = CallRegister(lib->library, path, registry);
  // Also after a failure: the types registered before it stay registered.
  for (const std::string& type : registry.TypeNames()) {
    const NodeTypeEntry* entry = registry.Find(type);
    if (entry != nullptr && entry->library == path) {
      reg->info.node_types.push_back(type);
    }
  }
  lib->registrations.push_back(std::move(reg));
  const Registration& done = *lib->registrations.back();
  if (!done.status.ok()) return done.status;
  return &done.info;
}

Status PluginLoader::LoadAll(NodeRegistry& registry) {
  std::set<std::string> seen;
  std::vector<std::string> paths;
  for (const std::string& folder : SearchPath()) {
    boost::system::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    std::vector<std::string> files;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end;
         it.increment(ec)) {
      const std::string file = it->path().filename().string();
      if (file.rfind(kLibraryPrefix, 0) == 0 &&
          EndsWith(file, kLibrarySuffix) &&
          fs::is_regular_file(it->path(), ec)) {
        files.push_back(file);
      }
    }
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
      // First hit per name wins, as for Find().
      if (seen.insert(file).second) {
        paths.push_back((fs::path(folder) / file).string());
      }
    }
  }
  std::vector<Status> failures;
  for (const std::string& path : paths) {
    StatusOr<const PluginInfo*> info = Load(path, registry);
    if (!info.ok()) failures.push_back(info.status());
  }
  if (failures.empty()) return Status::Ok();
  std::string message = std::to_string(failures.size()) + " of " +
                        std::to_string(paths.size()) +
                        " plugin libraries failed to load:";
  for (const Status& failure : failures) message += "\n  " + failure.ToString();
  return Status(failures.front().code(), message);
}

std::vector<const PluginInfo*> PluginLoader::loaded() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<const PluginInfo*> result;
  for (const auto& lib : libraries_) {
    for (const auto& reg : lib->registrations) {
      if (reg->status.ok() && !reg->superseded) {
        result.push_back(&reg->info);
        break;  // one entry per library
      }
    }
  }
  return result;
}

Status CheckPluginHeader(const RirPluginHeader& plugin,
                         const RirPluginHeader& host,
                         const std::string& library_path) {
  // struct_size and abi_version first: when they differ, the other fields
  // may not even be where this host expects them.
  if (plugin.struct_size != host.struct_size) {
    return Mismatch(library_path, "struct_size",
                    std::to_string(plugin.struct_size),
                    std::to_string(host.struct_size));
  }
  if (plugin.abi_version != host.abi_version) {
    return Mismatch(library_path, "abi_version",
                    std::to_string(plugin.abi_version),
                    std::to_string(host.abi_version));
  }
  const std::pair<const char*, const char * RirPluginHeader::*> fields[] = {
      {"engine_version", &RirPluginHeader::engine_version},
      {"compiler", &RirPluginHeader::compiler},
      {"stdlib_abi", &RirPluginHeader::stdlib_abi},
      {"eigen_version", &RirPluginHeader::eigen_version},
      {"opencv_version", &RirPluginHeader::opencv_version},
      {"pcl_version", &RirPluginHeader::pcl_version},
      {"ceres_version", &RirPluginHeader::ceres_version},
      {"octomap_version", &RirPluginHeader::octomap_version},
      {"build_type", &RirPluginHeader::build_type},
  };
  for (const auto& [field, member] : fields) {
    const std::string plugin_value = OrNull(plugin.*member);
    const std::string host_value = OrNull(host.*member);
    if (plugin_value != host_value) {
      return Mismatch(library_path, field, Quoted(plugin_value),
                      Quoted(host_value));
    }
  }
  return Status::Ok();
}

}  // namespace rir
