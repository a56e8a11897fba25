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

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "plugins/sim/place.h"

namespace rir::sim {

inline constexpr int kTextureSize = 256;  // a power of two (Sample masks)

struct Material {
  std::string recipe;
  // Level 0 is kTextureSize² texels, each texel_m wide; level k halves it
  // (down to 4²). BGR, 8 bit, continuous, tiles seamlessly.
  std::vector<cv::Mat> mips;
  double texel_m = 0.004;
  // Infrared behaviour for the depth sensor: probability that a pixel of
  // this material has no depth (dark, glossy or transparent surfaces).
  float depth_dropout = 0.0f;
  float specular = 0.0f;  // 0..1 gloss, adds a highlight

  // Albedo (BGR, 0..1) at texture coordinates in metres, bilinear in the
  // mip level round(log2(footprint / texel)) (clamped to the levels), the
  // footprint being the pixel's size on the surface in metres. Inline and
  // allocation-free: the renderer calls it once per pixel.
  cv::Vec3f Sample(float u_m, float v_m, float footprint_m) const {
    // round(log2(r)) is the binary exponent of r·√2: read from the bits.
    const float r = footprint_m * inv_texel_m * 1.41421356f;
    uint32_t bits;
    std::memcpy(&bits, &r, sizeof(bits));
    const int level = std::clamp(static_cast<int>((bits >> 23) & 0xFF) - 127, 0,
                                 static_cast<int>(mips.size()) - 1);
    const cv::Mat& img = mips[level];
    const int mask = img.cols - 1;
    const float scale = inv_texel_m / static_cast<float>(1 << level);
    const float x = u_m * scale - 0.5f, y = v_m * scale - 0.5f;
    int ix = static_cast<int>(x), iy = static_cast<int>(y);
    ix -= x < ix;  // floor for negative coordinates
    iy -= y < iy;
    const float ax = x - ix, ay = y - iy;
    // Two's complement & mask is the positive modulo of a power of two.
    const int x0 = ix & mask, y0 = iy & mask, x1 = (ix + 1) & mask,
              y1 = (iy + 1) & mask;
    const uint8_t* r0 = img.ptr<uint8_t>(y0);
    const uint8_t* r1 = img.ptr<uint8_t>(y1);
    const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay),
                w10 = (1 - ax) * ay, w11 = ax * ay;
    cv::Vec3f out;
    for (int k = 0; k < 3; ++k) {
      out[k] = (w00 * r0[3 * x0 + k] + w01 * r0[3 * x1 + k] +
                w10 * r1[3 * x0 + k] + w11 * r1[3 * x1 + k]) *
               (1.0f / 255.0f);
    }
    return out;
  }
  float inv_texel_m = 250.0f;  // 1 / texel_m, set by BakeMaterial
};

// Bakes the material of `spec`. Unknown recipes are an error naming the
// list of known ones.
StatusOr<Material> BakeMaterial(const TextureSpec& spec);
const std::vector<std::string>& RecipeNames();

}  // namespace rir::sim
