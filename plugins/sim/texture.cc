#include "plugins/sim/texture.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace rir::sim {
namespace {

constexpr int N = kTextureSize;

uint32_t Hash(uint32_t seed, int x, int y) {
  uint32_t h = seed * 0x9E3779B1u ^ (static_cast<uint32_t>(x) * 0x85EBCA77u) ^
               (static_cast<uint32_t>(y) * 0xC2B2AE3Du);
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}
float Unit(uint32_t h) { return (h & 0xFFFFFF) / float(0xFFFFFF); }

// Value noise with `cells` lattice cells across the tile, periodic in it.
float Noise(uint32_t seed, float x, float y, int cells) {
  const float fx = x * cells / N, fy = y * cells / N;
  const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  float tx = fx - ix, ty = fy - iy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  auto v = [&](int a, int b) {
    return Unit(Hash(seed, ((a % cells) + cells) % cells, ((b % cells) + cells) % cells));
  };
  const float a = v(ix, iy) + (v(ix + 1, iy) - v(ix, iy)) * tx;
  const float b = v(ix, iy + 1) + (v(ix + 1, iy + 1) - v(ix, iy + 1)) * tx;
  return a + (b - a) * ty;
}
float Fbm(uint32_t seed, float x, float y, int cells, int octaves) {
  float sum = 0, amp = 0.5f, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * Noise(seed + o * 101u, x, y, cells << o);
    norm += amp;
    amp *= 0.5f;
  }
  return sum / norm;
}

cv::Vec3f Bgr(const Eigen::Vector3d& rgb) {
  return cv::Vec3f(rgb.z(), rgb.y(), rgb.x());
}
cv::Scalar Scalar255(const cv::Vec3f& bgr) {
  return cv::Scalar(bgr[0] * 255, bgr[1] * 255, bgr[2] * 255);
}

// Per-texel function -> tile.
template <typename F>
cv::Mat Fill(F f) {
  cv::Mat img(N, N, CV_8UC3);
  for (int y = 0; y < N; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < N; ++x) {
      const cv::Vec3f c = f(x + 0.5f, y + 0.5f);
      for (int k = 0; k < 3; ++k) {
        row[x][k] = cv::saturate_cast<uint8_t>(c[k] * 255.0f);
      }
    }
  }
  return img;
}

// Dense printed detail (labels, covers): blocks of colour and lines of text.
cv::Mat Print(uint32_t seed, cv::Vec3f base, cv::Vec3f second) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0, 1);
  cv::Mat img(N, N, CV_8UC3, Scalar255(base));
  auto random_color = [&] {
    return cv::Scalar(u01(rng) * 255, u01(rng) * 255, u01(rng) * 255);
  };
  for (int i = 0; i < 5; ++i) {
    cv::Point a(rng() % N, rng() % N);
    cv::Point b(a.x + 20 + rng() % 120, a.y + 10 + rng() % 80);
    cv::rectangle(img, a, b, i == 0 ? Scalar255(second) : random_color(),
                  cv::FILLED);
  }
  for (int i = 0; i < 3; ++i) {
    cv::circle(img, cv::Point(rng() % N, rng() % N), 8 + rng() % 30,
               random_color(), cv::FILLED, cv::LINE_AA);
  }
  static const char* kWords[] = {"ROBOT", "room", "Tea", "box", "NEW",
                                 "milk", "2016", "lab", "data", "SUN",
                                 "rgb-d", "Kx", "office", "mix", "best"};
  for (int line = 0; line < 9; ++line) {
    std::string text;
    for (int w = 0; w < 3; ++w) text += std::string(kWords[rng() % 15]) + " ";
    const double scale = 0.4 + u01(rng) * 0.8;
    const cv::Scalar ink = u01(rng) < 0.6 ? cv::Scalar(20, 20, 20) : random_color();
    cv::putText(img, text, cv::Point(rng() % 60, 20 + line * 28),
                cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1 + rng() % 2,
                cv::LINE_AA);
  }
  return img;
}

cv::Mat Keys(uint32_t seed, cv::Vec3f base) {
  cv::Mat img(N, N, CV_8UC3, Scalar255(base * 0.6f));
  std::mt19937 rng(seed);
  const int pitch = 19;
  for (int y = 2; y + pitch <= N; y += pitch) {
    for (int x = 2; x + pitch <= N; x += pitch) {
      cv::rectangle(img, {x, y}, {x + pitch - 4, y + pitch - 4},
                    Scalar255(base * 1.3f + cv::Vec3f(0.05f, 0.05f, 0.05f)),
                    cv::FILLED);
      const char c[2] = {static_cast<char>('A' + rng() % 26), 0};
      cv::putText(img, c, {x + 4, y + 12}, cv::FONT_HERSHEY_PLAIN, 0.7,
                  cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
    }
  }
  return img;
}

cv::Mat Board(uint32_t seed, cv::Vec3f base) {
  cv::Mat img(N, N, CV_8UC3, Scalar255(base));
  std::mt19937 rng(seed);
  for (int i = 0; i < 4; ++i) {
    cv::putText(img, i % 2 ? "x = R t" : "todo: sfm",
                cv::Point(10 + rng() % 80, 40 + i * 50),
                cv::FONT_HERSHEY_SCRIPT_SIMPLEX, 0.9,
                i % 2 ? cv::Scalar(160, 60, 40) : cv::Scalar(60, 60, 60), 2,
                cv::LINE_AA);
  }
  return img;
}

cv::Mat Leaves(uint32_t seed, cv::Vec3f base) {
  cv::Mat img(N, N, CV_8UC3, Scalar255(base * 0.5f));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0, 1);
  for (int i = 0; i < 160; ++i) {
    const float k = 0.6f + u01(rng) * 0.9f;
    cv::ellipse(img, cv::Point(rng() % N, rng() % N),
                cv::Size(6 + rng() % 14, 3 + rng() % 6), u01(rng) * 180, 0, 360,
                Scalar255(base * k), cv::FILLED, cv::LINE_AA);
  }
  return img;
}

struct Recipe {
  const char* name;
  double texel_m;
  float dropout;
  float specular;
};
const Recipe kRecipes[] = {
    {"board", 0.006, 0.0f, 0.3f},  {"carpet", 0.004, 0.0f, 0.0f},
    {"fabric", 0.002, 0.0f, 0.0f}, {"glass", 0.005, 0.9f, 0.6f},
    {"granite", 0.002, 0.0f, 0.2f}, {"keys", 0.0018, 0.1f, 0.0f},
    {"leaves", 0.002, 0.05f, 0.0f}, {"metal", 0.003, 0.05f, 0.4f},
    {"paint", 0.008, 0.0f, 0.0f},  {"plastic", 0.003, 0.0f, 0.2f},
    {"print", 0.0012, 0.0f, 0.1f}, {"screen", 0.003, 0.5f, 0.7f},
    {"tiles", 0.0025, 0.0f, 0.2f}, {"wood", 0.002, 0.0f, 0.1f},
};

}  // namespace

const std::vector<std::string>& RecipeNames() {
  static const auto* names = [] {
    auto* v = new std::vector<std::string>;
    for (const Recipe& r : kRecipes) v->push_back(r.name);
    return v;
  }();
  return *names;
}

StatusOr<Material> BakeMaterial(const TextureSpec& spec) {
  const Recipe* recipe = nullptr;
  for (const Recipe& r : kRecipes) {
    if (spec.recipe == r.name) recipe = &r;
  }
  if (recipe == nullptr) {
    std::string names;
    for (const auto& n : RecipeNames()) names += (names.empty() ? "" : ", ") + n;
    return InvalidArgumentError("unknown texture recipe '" + spec.recipe +
                                "' (known: " + names + ")");
  }
  const uint32_t s = spec.seed;
  const cv::Vec3f base = Bgr(spec.color);
  // The second colour defaults to a seed-dependent hue so that instances of
  // one model with default colours still differ.
  const cv::Vec3f second =
      spec.color2 ? Bgr(*spec.color2)
                  : cv::Vec3f(Unit(Hash(s, 1, 0)), Unit(Hash(s, 2, 0)),
                              Unit(Hash(s, 3, 0)));
  Material m;
  m.recipe = spec.recipe;
  m.texel_m = recipe->texel_m;
  m.inv_texel_m = static_cast<float>(1.0 / recipe->texel_m);
  m.depth_dropout = recipe->dropout;
  m.specular = recipe->specular;
  const std::string& r = spec.recipe;
  cv::Mat tile;
  if (r == "paint" || r == "plastic" || r == "glass" || r == "screen") {
    const float amp = r == "paint" ? 0.035f : 0.06f;
    tile = Fill([&](float x, float y) {
      return base * (1 - amp + 2 * amp * Fbm(s, x, y, 4, 3)) +
             cv::Vec3f::all(0.012f * (Unit(Hash(s, int(x), int(y))) - 0.5f));
    });
  } else if (r == "carpet" || r == "fabric") {
    const int cells = r == "carpet" ? 32 : 16;
    tile = Fill([&](float x, float y) {
      const float weave = r == "fabric" ? 0.08f * std::sin(x * 1.6f) * std::sin(y * 1.6f) : 0;
      const float mottled = 0.75f + 0.5f * Fbm(s, x, y, cells, 3);
      const float speck = 0.18f * (Unit(Hash(s + 7, int(x), int(y))) - 0.5f);
      const cv::Vec3f c = base * (mottled + weave + speck);
      return Fbm(s + 3, x, y, 8, 2) > 0.62f ? c * 0.6f + second * 0.4f * mottled : c;
    });
  } else if (r == "wood") {
    tile = Fill([&](float x, float y) {
      const float plank = std::floor(y / 64.0f);
      const float grain = std::sin((y + 18 * Fbm(s + plank, x, y, 8, 3)) * 0.45f +
                                   x * 0.01f + plank * 4.f);
      const float k = 0.78f + 0.16f * grain + 0.15f * Unit(Hash(s, int(plank), 0));
      return std::fmod(y, 64.0f) < 1.5f ? base * 0.45f : base * k;
    });
  } else if (r == "granite" || r == "tiles") {
    tile = Fill([&](float x, float y) {
      const float speck = Unit(Hash(s, int(x / 2), int(y / 2)));
      cv::Vec3f c = base * (0.85f + 0.3f * Fbm(s, x, y, 16, 2));
      if (r == "granite") {
        if (speck > 0.93f) c = c * 0.35f;
        if (speck < 0.04f) c = c * 1.3f;
      } else {
        const int tx = int(x) / 64, ty = int(y) / 64;
        c = c * (0.9f + 0.2f * Unit(Hash(s, tx, ty)));
        if (int(x) % 64 < 2 || int(y) % 64 < 2) c = base * 0.5f;
      }
      return c;
    });
  } else if (r == "metal") {
    tile = Fill([&](float x, float y) {
      return base * (0.88f + 0.2f * Fbm(s, x * 0.05f, y, 64, 2));
    });
  } else if (r == "print") {
    tile = Print(s, base, second);
  } else if (r == "keys") {
    tile = Keys(s, base);
  } else if (r == "board") {
    tile = Board(s, base);
  } else {  // leaves
    tile = Leaves(s, base);
  }
  m.mips.push_back(tile);
  while (m.mips.back().cols > 4) {
    cv::Mat down;
    cv::resize(m.mips.back(), down, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    m.mips.push_back(down);
  }
  return m;
}

}  // namespace rir::sim
