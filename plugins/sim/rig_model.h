#pragma once
// The robot's panoramic rig (paper §4.1): four RGB-D cameras on a 1.4 m
// shelf, yaw 0/90/180/270°, pitch +5/−10/−25/−40°, default OpenNI
// intrinsics (fx = fy = 570.3, cx = 319.5, cy = 239.5 at 640×480).
//
// NominalRig() is what the robot believes (rig.yaml of a training
// sequence); TrueRig() is what renders the images: the nominal extrinsics
// perturbed by a seeded random rotation (~1°) and translation (~1 cm), so
// calibration is part of the problem.

#include <cstdint>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir::sim {

struct RigOptions {
  int width = 640, height = 480;       // intrinsics scale with the size
  double mount_height_m = 1.4;         // camera centres above the floor
  double radial_offset_m = 0.06;       // camera centres from the rig axis
  double perturb_rotation_deg = 1.0;   // std dev per axis of the true rig
  double perturb_translation_m = 0.01; // std dev per axis of the true rig
};

Rig NominalRig(const RigOptions& options);
Rig TrueRig(const RigOptions& options, uint32_t seed);

// Parses "640x480"; error names the text.
Status ParseResolution(const std::string& text, int* width, int* height);

}  // namespace rir::sim
