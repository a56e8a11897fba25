#include "engine/runtime/plugin_abi.h"

namespace rir {

const RirPluginHeader& HostPluginHeader() {
  // Built from the same macros as every plugin's header, so a plugin of this
  // build compares equal field by field.
  static const RirPluginHeader header = {
      sizeof(RirPluginHeader), RIR_PLUGIN_ABI_VERSION, RIR_ENGINE_VERSION,
      RIR_COMPILER_ID,         RIR_STDLIB_ABI,         RIR_EIGEN_VERSION,
      RIR_OPENCV_VERSION,      RIR_PCL_VERSION,        RIR_CERES_VERSION,
      RIR_OCTOMAP_VERSION,     RIR_BUILD_TYPE,         "rir host"};
  return header;
}

}  // namespace rir
