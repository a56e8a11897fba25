#pragma once
// Loading plugin libraries through Boost.DLL.
//
// Search order for a plugin named "sources" (library librir_sources.so):
//   1. every folder of RIR_PLUGIN_PATH (colon-separated), in order;
//   2. the build tree's plugin folder (RIR_PLUGIN_BUILD_DIR);
//   3. the install folder (RIR_PLUGIN_INSTALL_DIR).
// A name containing '/' or ending in ".so" is taken as a path.
//
// Loading reads the plain-C header first (plugin_abi.h) and refuses, before
// calling anything else, a library whose ABI version, engine version,
// compiler, standard-library ABI, third-party versions or build type differ
// from the host's; the message names the library and both values. Then it
// calls the registration function (with NodeRegistry::SetCurrentLibrary set
// to the library path, so entries record where they came from). Libraries
// stay loaded for the lifetime of the process, also after a failed
// registration (some of its types may already be registered). Loading the
// same library twice into the same registry is a no-op that returns the
// first result; loading it into another registry registers it there too.
//
// Every error names the library path (or, for kNotFound, the folders tried):
//   kNotFound            no such plugin / missing rir_plugin_header or
//                        rir_plugin_register symbol
//   kInvalidArgument     not a loadable library (with the dlerror text)
//   kFailedPrecondition  header mismatch (field, plugin value, host value)
//   kAlreadyExists etc.  the registration function's own error
//   kInternal            the registration function threw

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/plugin_abi.h"
#include "engine/runtime/status.h"

namespace rir {

// A copy of a plugin's header, with owned strings.
struct PluginInfo {
  std::string name;  // "sources"
  std::string path;  // absolute path of the library
  uint32_t abi_version = 0;
  std::string engine_version, compiler, stdlib_abi, eigen_version,
      opencv_version, pcl_version, ceres_version, octomap_version, build_type,
      description;
  std::vector<std::string> node_types;  // registered by this library
};

class PluginLoader {
 public:
  static PluginLoader& Global();

  // Folders searched, in order (existing or not).
  std::vector<std::string> SearchPath() const;
  // Path of the library for `name`, or kNotFound listing the folders tried.
  StatusOr<std::string> Find(const std::string& name) const;

  // Loads `name_or_path` and registers its node types into `registry`.
  StatusOr<const PluginInfo*> Load(const std::string& name_or_path,
                                   NodeRegistry& registry);
  // Loads every librir_*.so found on the search path (first hit per name).
  // Tries all of them; the status lists every failure.
  Status LoadAll(NodeRegistry& registry);

  // Libraries loaded successfully, in load order (one entry per registry).
  std::vector<const PluginInfo*> loaded() const;

 private:
  struct Library;
  mutable std::mutex mu_;
  std::vector<std::unique_ptr<Library>> libraries_;
};

// Compares a plugin header with the host's; kFailedPrecondition naming the
// library, the field and both values on the first difference.
Status CheckPluginHeader(const RirPluginHeader& plugin,
                         const RirPluginHeader& host,
                         const std::string& library_path);

}  // namespace rir
