// Place: its measures, and where place files are found and read.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "plugins/sim/place.h"

namespace rir::sim {

double Place::FloorAreaM2() const {
  double total = 0;
  for (const Room& r : rooms) {
    double a = 0;
    for (size_t i = 0; i < r.polygon_m.size(); ++i) {
      const auto& p = r.polygon_m[i];
      const auto& q = r.polygon_m[(i + 1) % r.polygon_m.size()];
      a += p.x() * q.y() - q.x() * p.y();
    }
    total += std::abs(a) / 2;
  }
  return total;
}

const PlaceObject* Place::FindObject(const std::string& id) const {
  for (const PlaceObject& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

StatusOr<Place> LoadPlace(const std::string& path, const std::string& variant) {
  std::ifstream in(path);
  if (!in) return NotFoundError("cannot open place file " + path);
  std::stringstream text;
  text << in.rdbuf();
  return ParsePlace(text.str(), path, variant);
}

static std::string PlacesDir() {
  if (const char* env = std::getenv("RIR_SIM_PLACES_DIR")) return env;
#ifdef RIR_SOURCE_DIR
  return std::string(RIR_SOURCE_DIR) + "/plugins/sim/places";
#else
  return "plugins/sim/places";
#endif
}

std::vector<std::string> BuiltinPlaceNames() {
  return {"demo", "kitchen", "office", "tea_area", "meeting_place"};
}

StatusOr<std::string> ResolvePlacePath(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  const std::string builtin = PlacesDir() + "/" + name_or_path + ".yaml";
  if (fs::is_regular_file(builtin)) return builtin;
  std::string names;
  for (const auto& n : BuiltinPlaceNames())
    names += (names.empty() ? "" : ", ") + n;
  return NotFoundError("no place file or built-in place '" + name_or_path +
                       "' (built-in: " + names + "; looked in " + PlacesDir() +
                       ")");
}

}  // namespace rir::sim
