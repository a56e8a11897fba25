#pragma once
// CPU z-buffer rasteriser for the simulator's scenes.
//
// Two passes: (1) every triangle in view is clipped at the near plane and
// scan-converted, keeping per pixel the nearest triangle (1/z is linear in
// the image, computed exactly from the triangle's plane); (2) each pixel is
// shaded once: the 3D point is the view ray's intersection with the
// triangle's plane, so depth and texture coordinates are exact and
// perspective-correct by construction. Shading is ambient + Lambertian
// point lights (+ a small Blinn highlight on glossy materials), no shadows.
//
// Depth is the z coordinate in the camera optical frame (what a structured
// light sensor measures), not the range along the ray. Pixel (u, v) samples
// the ray through its centre at integer coordinates (OpenCV convention,
// matching cx = 319.5 for a 640 wide image).

#include <opencv2/core.hpp>

#include "engine/vision/types.h"
#include "plugins/sim/scene.h"

namespace rir::sim {

struct Lighting {
  float ambient = 0.38f;   // fraction of albedo lit without any light
  float gain = 1.0f;       // overall light level (train 1, test lower)
  cv::Vec3f tint_bgr = cv::Vec3f(1, 1, 1);
  int max_lights = 4;      // the nearest lights to the camera are used
};

// Ideal (noise-free) images of one camera plus what the sensor model needs.
struct RenderOutput {
  cv::Mat color;        // CV_8UC3 BGR
  cv::Mat depth;        // CV_32FC1 metres along the optical axis, 0 = empty
  cv::Mat instance;     // CV_32SC1 instance id, 0 = nothing
  cv::Mat category;     // CV_32SC1 category id (catalogue.h), 0 = nothing
  cv::Mat incidence;    // CV_32FC1 |cos| of ray vs surface normal
  cv::Mat dropout;      // CV_32FC1 material probability of missing depth
};

// Renders `scene` as seen by `camera` at `world_from_camera`. Thread-safe:
// several calls may run at once on one scene.
void Render(const Scene& scene, const Camera& camera,
            const Rigid3d& world_from_camera, const Lighting& lighting,
            RenderOutput* out);

}  // namespace rir::sim
