// The lights of a phase: the place's lights with the test phase's changes,
// lamps and daylight through the windows; and light colour from a colour
// temperature.
#include <cmath>

#include "plugins/sim/scene.h"

namespace rir::sim {
namespace {

// Planck's law at one wavelength (nm), up to a constant factor.
double Planck(double nm, double kelvin) {
  const double hc_over_k_nm = 1.438777e7;  // h c / k_B in nm K
  return std::pow(nm, -5.0) / std::expm1(hc_over_k_nm / (nm * kelvin));
}

// sRGB luminance weights.
double Luminance(const Eigen::Vector3d& rgb) {
  return 0.2126 * rgb.x() + 0.7152 * rgb.y() + 0.0722 * rgb.z();
}

SceneLight ToScene(const Light& l) {
  const Eigen::Vector3d rgb = LightColorRgb(l.color_temperature_k);
  return {
      l.position_m.cast<float>(), static_cast<float>(l.intensity),
      Eigen::Vector3f(static_cast<float>(rgb.z()), static_cast<float>(rgb.y()),
                      static_cast<float>(rgb.x()))};
}

}  // namespace

Eigen::Vector3d LightColorRgb(double kelvin) {
  if (kelvin <= 0) return Eigen::Vector3d::Ones();
  // The black body sampled at the peaks of a camera's red, green and blue
  // filters, relative to 6500 K: a 2700 K bulb is orange and a 10000 K
  // overcast sky blue, as a camera set for daylight sees them.
  const double nm[3] = {600, 540, 460};
  Eigen::Vector3d rgb;
  for (int c = 0; c < 3; ++c)
    rgb[c] = Planck(nm[c], kelvin) / Planck(nm[c], 6500);
  return rgb / Luminance(rgb);
}

std::vector<Light> PlaceLights(const Place& place) {
  if (!place.lights.empty()) return place.lights;
  std::vector<Light> lights;
  for (const Room& r : place.rooms) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : r.polygon_m) c += p;
    c /= static_cast<double>(r.polygon_m.size());
    Light l;
    l.position_m = Eigen::Vector3d(c.x(), c.y(), r.wall_height_m - 0.2);
    lights.push_back(l);
  }
  return lights;
}

StatusOr<std::vector<SceneLight>> PhaseLights(
    const Place& place, Phase phase, const std::vector<PlacedObject>& objects) {
  std::vector<Light> lights = PlaceLights(place);
  double daylight = place.daylight;
  if (phase == Phase::kTest) {
    for (const TestChanges::LightChange& c : place.test.light_changes) {
      if (c.index < 0 || c.index >= static_cast<int>(lights.size())) {
        return InvalidArgumentError(
            place.file + ":" + std::to_string(c.line) +
            ": test_changes.lights: index " + std::to_string(c.index) +
            " is not a light (the place has " + std::to_string(lights.size()) +
            (place.lights.empty() ? ", one per room" : "") + ")");
      }
      Light& l = lights[static_cast<size_t>(c.index)];
      if (c.intensity) l.intensity = *c.intensity;
      if (c.color_temperature_k) l.color_temperature_k = *c.color_temperature_k;
    }
    lights.insert(lights.end(), place.test.lamps.begin(),
                  place.test.lamps.end());
    daylight = place.test.daylight.value_or(place.daylight);
  }
  std::vector<SceneLight> out;
  for (const Light& l : lights) {
    if (l.intensity > 0) out.push_back(ToScene(l));
  }
  if (daylight > 0) {
    for (const PlacedObject& o : objects) {
      if (o.spec.model != "window") continue;
      // Windows face +x into the room; the light stands for the sky seen
      // through the pane, at the pane's centre and a little inside.
      Light sky;
      sky.position_m =
          o.world_from_object * Eigen::Vector3d(0.6, 0, o.spec.size_m.z() / 2);
      sky.intensity = daylight;
      sky.color_temperature_k = 6500;
      out.push_back(ToScene(sky));
    }
  }
  return out;
}

}  // namespace rir::sim
