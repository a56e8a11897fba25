#pragma once
// Procedural materials, baked into tileable mip-mapped textures.
//
// Recipes (the `recipe` of a texture spec): paint (walls: nearly uniform,
// the low texture of real painted walls), carpet, tiles, wood, granite,
// fabric, plastic, metal, print (books, boxes, cans, pictures: dense
// high-contrast detail), keys (keyboards), board (whiteboard with faint
// writing), leaves, screen (dark, glossy), glass. Colours and patterns come
// from the spec's colours and seed, so two specs with equal recipe, colours
// and seed give identical textures (twins) and any other difference gives a
// different one.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/runtime/status.h"
#include "plugins/sim/place.h"

namespace rir::sim {

struct Material {
  std::string recipe;
  // Level 0 is kTextureSize² texels, each texel_m wide; level k halves it.
  // BGR, 8 bit, tiles seamlessly.
  std::vector<cv::Mat> mips;
  double texel_m = 0.004;
  // Infrared behaviour for the depth sensor: probability that a pixel of
  // this material has no depth (dark, glossy or transparent surfaces).
  float depth_dropout = 0.0f;
  float specular = 0.0f;  // 0..1 gloss, adds a highlight

  // Albedo (BGR, 0..1) at texture coordinates in metres, with the mip level
  // chosen from the pixel footprint on the surface (metres per pixel).
  cv::Vec3f Sample(float u_m, float v_m, float footprint_m) const;
};

inline constexpr int kTextureSize = 256;

// Bakes the material of `spec`. Unknown recipes are an error naming the
// list of known ones.
StatusOr<Material> BakeMaterial(const TextureSpec& spec);
const std::vector<std::string>& RecipeNames();

}  // namespace rir::sim
