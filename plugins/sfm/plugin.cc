// librir_sfm.so: panoramic RGB-D structure from motion (paper §4.3).
#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "plugins/sfm/pipeline/keypoints.h"
#include "plugins/sfm/nodes.h"

RIR_PLUGIN("sfm: panoramic RGB-D structure from motion") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(registry.types().Register(
      {rir::TypeKey<rir::sfm::FrameKeypoints>(),
       "lifted SIFT keypoints of one rig frame", nullptr, nullptr}));
  RIR_RETURN_IF_ERROR(
      registry.types().Register({rir::TypeKey<rir::ColoredCloud>(),
                                 "coloured point cloud", nullptr, nullptr}));
  RIR_RETURN_IF_ERROR(rir::sfm::RegisterKeypointsNode(registry));
  RIR_RETURN_IF_ERROR(rir::sfm::RegisterPanoramicSfmNode(registry));
  RIR_RETURN_IF_ERROR(rir::sfm::RegisterWriteSfmNode(registry));
  return rir::Status::Ok();
}
