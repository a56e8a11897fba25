// Entry points of librir_sources.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "plugins/sources/dataset_source.h"

RIR_PLUGIN(
    "sources: dataset readers (rig sequence, TUM, 7-Scenes/SUN3D, "
    "APC, ICL), in-memory sequences and writers (rig sequence, TUM "
    "trajectory, PLY)") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterRigSequence(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterTumRgbd(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterFrameFolder(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterApc(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterIcl(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterAuto(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterCollectSequence(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterWriteRigSequence(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterWriteTrajectory(registry));
  RIR_RETURN_IF_ERROR(rir::sources::RegisterWritePointCloud(registry));
  return rir::Status::Ok();
}
