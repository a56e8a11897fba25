#pragma once
// The plugin ABI: what every plugin library exports, and how.
//
// A plugin library exports exactly two symbols, as Boost.DLL aliases (only
// alias names are stable across compilers; see <boost/dll/alias.hpp>):
//   rir_plugin_header    -> const RirPluginHeader* ()   plain C, read first
//   rir_plugin_register  -> rir::Status (rir::NodeRegistry&)
// The host loads the library, calls the header function, compares every
// field with its own build (CheckPluginHeader in plugin_loader.h) and only
// then calls the registration function. A library is never unloaded.
//
// Write a plugin's entry point with the macro at the end of this file, at
// global namespace scope of exactly one source file of the plugin:
//
//   RIR_PLUGIN("sources: dataset readers and writers") {
//     RIR_RETURN_IF_ERROR(registry.Register<RigSequenceSource>());
//     return rir::Status::Ok();
//   }
//
// Versions of the third-party libraries come from compile definitions that
// the top-level CMakeLists.txt sets for every target (one set of flags for
// the whole build), so this header includes none of them.

#include <boost/dll/alias.hpp>
#include <cstdint>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/status.h"

// Bump when RirPluginHeader, Node, NodeContext, Packet, Params or the
// registries change in a way that breaks binary compatibility.
// 3: NodeContext::run_failed, ParamDef::path_role.
#define RIR_PLUGIN_ABI_VERSION 3u

#ifndef RIR_ENGINE_VERSION
#define RIR_ENGINE_VERSION "0.0.0"
#endif
#ifndef RIR_EIGEN_VERSION
#define RIR_EIGEN_VERSION "none"
#endif
#ifndef RIR_OPENCV_VERSION
#define RIR_OPENCV_VERSION "none"
#endif
#ifndef RIR_PCL_VERSION
#define RIR_PCL_VERSION "none"
#endif
#ifndef RIR_CERES_VERSION
#define RIR_CERES_VERSION "none"
#endif
#ifndef RIR_OCTOMAP_VERSION
#define RIR_OCTOMAP_VERSION "none"
#endif
#ifndef RIR_BUILD_TYPE
#define RIR_BUILD_TYPE "unknown"
#endif

#define RIR_STRINGIFY_INNER(x) #x
#define RIR_STRINGIFY(x) RIR_STRINGIFY_INNER(x)

#if defined(__clang__)
#define RIR_COMPILER_ID "clang " __clang_version__
#elif defined(__GNUC__)
#define RIR_COMPILER_ID \
  "gcc " RIR_STRINGIFY(__GNUC__) "." RIR_STRINGIFY(__GNUC_MINOR__)
#else
#define RIR_COMPILER_ID "unknown"
#endif

#if defined(_GLIBCXX_USE_CXX11_ABI)
#define RIR_STDLIB_ABI \
  "libstdc++ cxx11abi=" RIR_STRINGIFY(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define RIR_STDLIB_ABI "libc++ " RIR_STRINGIFY(_LIBCPP_VERSION)
#else
#define RIR_STDLIB_ABI "unknown"
#endif

extern "C" {

// Plain C so the host can read it before trusting any C++ type.
struct RirPluginHeader {
  uint32_t struct_size;  // sizeof(RirPluginHeader) of the plugin's build
  uint32_t abi_version;  // RIR_PLUGIN_ABI_VERSION
  const char* engine_version;
  const char* compiler;
  const char* stdlib_abi;
  const char* eigen_version;
  const char* opencv_version;
  const char* pcl_version;
  const char* ceres_version;
  const char* octomap_version;
  const char* build_type;
  const char* description;  // one line: what the plugin provides
};

typedef const RirPluginHeader* (*RirPluginHeaderFn)();
}

namespace rir {
using PluginRegisterFn = Status (*)(NodeRegistry&);
// The alias names the loader looks up.
inline constexpr const char kPluginHeaderSymbol[] = "rir_plugin_header";
inline constexpr const char kPluginRegisterSymbol[] = "rir_plugin_register";
// The header of the running host, built with the same macros.
const RirPluginHeader& HostPluginHeader();
}  // namespace rir

// Defines and exports only the header function (alias rir_plugin_header).
// RIR_PLUGIN uses it; on its own it is for tests of the loader. Functions
// are static (internal linkage): only the aliases are visible outside.
#define RIR_PLUGIN_HEADER(description_text)                                  \
  static const RirPluginHeader* RirPluginHeaderImpl() {                      \
    static const RirPluginHeader header = {                                  \
        sizeof(RirPluginHeader), RIR_PLUGIN_ABI_VERSION, RIR_ENGINE_VERSION, \
        RIR_COMPILER_ID,         RIR_STDLIB_ABI,         RIR_EIGEN_VERSION,  \
        RIR_OPENCV_VERSION,      RIR_PCL_VERSION,        RIR_CERES_VERSION,  \
        RIR_OCTOMAP_VERSION,     RIR_BUILD_TYPE,         description_text};  \
    return &header;                                                          \
  }                                                                          \
  BOOST_DLL_ALIAS(RirPluginHeaderImpl, rir_plugin_header)

// Defines the two exported entry points. The body that follows the macro is
// the registration function; it sees `registry` (rir::NodeRegistry&). The
// loader catches exceptions thrown from it.
#define RIR_PLUGIN(description_text)                                         \
  RIR_PLUGIN_HEADER(description_text)                                        \
  static ::rir::Status RirPluginRegisterImpl(::rir::NodeRegistry& registry); \
  BOOST_DLL_ALIAS(RirPluginRegisterImpl, rir_plugin_register)                \
  static ::rir::Status RirPluginRegisterImpl(::rir::NodeRegistry& registry)
