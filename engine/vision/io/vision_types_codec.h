#pragma once
// Byte codecs (TypeInfo::encode/decode, type_codec.h) of the vision and
// annotation payload types, for the run cache: rir.Rigid3d, rir.Pose2d,
// rir.Camera, rir.Rig, rir.Trajectory, rir.InstanceTable, rir.LabelMap,
// rir.ImageSelection, rir.LabelMapSet, rir.InstanceAssociation,
// rir.AnnotationSet and rir.Artifacts. Binary, doubles by their bits and images by their
// pixels, so that a decoded value is bit-identical to the encoded one (the
// text files of trajectory_io/rig_io are for people and other tools).

#include "engine/runtime/type_registry.h"

namespace rir {

// Sets the codec of `info` when its key is one of the types above; leaves
// other keys alone.
void SetVisionTypeCodec(TypeInfo* info);

}  // namespace rir
