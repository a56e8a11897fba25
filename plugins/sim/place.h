#pragma once
// A place: rooms, openings, lights, objects from the catalogue, the scan
// paths' settings and the test-phase changes. Read from YAML
// (docs/places.md); every error names the file and line.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace rir::sim {

// A texture recipe (texture.h): recipe name, colours and a seed. Objects
// with the same recipe, colours and seed look identical (twins).
struct TextureSpec {
  std::string recipe;
  Eigen::Vector3d color = Eigen::Vector3d(0.8, 0.8, 0.8);  // RGB 0..1
  std::optional<Eigen::Vector3d> color2;                   // second colour
  uint32_t seed = 0;
};

struct Room {
  std::string name;
  std::vector<Eigen::Vector2d> polygon_m;  // floor outline, either winding
  double wall_height_m = 2.6;
  TextureSpec wall, floor, ceiling;
  int line = 0;
};

// A door-sized hole in the walls between two rooms (or a room and outside).
struct Opening {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  // on the wall line
  double width_m = 0.9, height_m = 2.1;
  int line = 0;
};

struct Light {
  Eigen::Vector3d position_m = Eigen::Vector3d(0, 0, 2.4);
  double intensity = 1.0;  // relative; 1 = a ceiling light
  // Colour of the light as a black body's temperature (1000..20000 K);
  // 0 = neutral white (what the camera's white balance is set for).
  double color_temperature_k = 0;
  int line = 0;
};

struct ObjectPose {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double yaw_deg = 0;
  std::optional<double> z_m;  // explicit base height; else from support
  std::string on;             // id of the support object, "" = floor
  int level = -1;             // shelf board, -1 = top
};

struct PlaceObject {
  std::string id;     // unique name in the place
  std::string model;  // catalogue model (= category)
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  ObjectPose pose;
  std::vector<TextureSpec> textures;  // per material slot (may be partial)
  std::string twin_of;                // same look as this object
  int line = 0;
};

struct ScanSettings {
  // Training: rotate-and-move (paper §4.2).
  double move_step_m = 0.3;      // distance between stops
  double turn_deg = 720.0;       // rotation at each stop
  double angle_step_deg = 30.0;  // rotation between frames
  double clearance_m = 0.35;     // robot radius + margin from furniture
  Eigen::Vector2d start_m = Eigen::Vector2d(std::nan(""), std::nan(""));
  // Test: a smooth path through free space.
  double test_step_m = 0.05;           // travel between frames
  double test_yaw_amplitude_deg = 40;  // the robot looks around as it drives
  double test_waypoint_spacing_m = 1.0;
  double frame_rate_hz = 30.0;  // timestamps
};

struct TestChanges {
  struct Move {
    std::string id;
    ObjectPose pose;
    int line = 0;
  };
  std::vector<Move> moved;
  std::vector<std::string> removed;
  std::vector<int> removed_lines;  // file line of each removed entry
  std::vector<PlaceObject> added;  // "new" in the file
  // Seeded top-up of the listed changes (place_gen.h); off unless the file
  // has `generate:`. Fractions of the movable objects (moved, removed) and
  // of all objects (new).
  struct Generate {
    bool enabled = false;
    uint32_t seed = 1;
    double moved_fraction = 0.2, removed_fraction = 0.05, new_fraction = 0.06;
    // Harder revisits (docs/places.md, "Difficulty"); all off by default.
    double lights_off_fraction = 0;  // of the place's lights, switched off
    int lamps = 0;                   // warm lamps switched on (2400-3200 K)
    bool corner_lamps = false;       // a warm lamp in every room corner
    int swaps = 0;                   // pairs of small objects swapped
    double doors_opened_fraction = 0;  // of the doors, opened 60-100 deg
    // New look-alikes (same model and look as a movable object) beside
    // their original or where a removed object stood, of the movable
    // objects.
    double lookalike_fraction = 0;
    int line = 0;
  } generate;
  // Lighting change train -> test (sensor realism): gain and colour tint
  // of all light (the camera's white balance).
  double light_gain = 0.85;
  Eigen::Vector3d light_tint = Eigen::Vector3d(1.0, 0.95, 0.85);
  // A place light switched off (intensity 0), dimmed or of another colour
  // in the test phase ("lights" in the file; index into Place::lights).
  struct LightChange {
    int index = 0;
    std::optional<double> intensity;
    std::optional<double> color_temperature_k;
    int line = 0;
  };
  std::vector<LightChange> light_changes;
  std::vector<Light> lamps;       // lights on in the test phase only
  std::optional<double> ambient;  // test ambient level; default as training
  // Daylight through the windows in the test phase (a light inside each
  // window, 6500 K); Place::daylight is the training phase's.
  std::optional<double> daylight;
  double exposure_bias = 1.0;  // auto exposure's target brightness x bias
  // Two objects that exchange their places (poses) in the test phase.
  struct Swap {
    std::string a, b;
    int line = 0;
  };
  std::vector<Swap> swapped;
  // A door turned open about its hinge (the -y end of its leaf) into the
  // room by angle_deg (negative: the other way round, hinge at +y).
  struct Opening {
    std::string id;
    double angle_deg = 90;
    int line = 0;
  };
  std::vector<Opening> opened;
};

struct Place {
  std::string name;
  std::string description;
  std::string file;  // where it was read from, for messages
  uint32_t seed = 1;
  std::vector<Room> rooms;
  std::vector<Opening> openings;
  std::vector<Light> lights;
  double ambient = 0.38;   // light reaching every surface (fraction of albedo)
  double daylight = 0.0;   // training: light through each window (0: night)
  std::vector<PlaceObject> objects;
  ScanSettings scan;
  TestChanges test;  // the test phase in use (the default or a variant's)
  // Other test phases of the same place by name ("test_variants" in the
  // file, e.g. `mild`); LoadPlace(path, name) puts one in `test`.
  std::map<std::string, TestChanges> test_variants;
  std::string test_variant;  // the name in `test`; "" = the default
  // Paper Table 1 targets, when the place stands for one of its places.
  std::map<std::string, double> reference;

  // Floor area of all rooms, m².
  double FloorAreaM2() const;
  const PlaceObject* FindObject(const std::string& id) const;
};

// Parses a place file (objects' sizes, supports and textures filled from
// the catalogue) and validates it (ValidatePlace). Errors read
// "FILE:LINE: what is wrong".
// With `variant` set, the test phase is that entry of `test_variants`
// (an unknown name fails, listing the file's variants).
StatusOr<Place> LoadPlace(const std::string& path,
                          const std::string& variant = "");
StatusOr<Place> ParsePlace(const std::string& yaml_text,
                           const std::string& file_for_messages,
                           const std::string& variant = "");

// Checks a parsed place: known models, unique ids, supports exist, rooms
// are simple polygons, every object lies inside a room, no two objects
// overlap (in training, and in testing after the changes).
Status ValidatePlace(const Place& place);

// Path of a built-in place ("kitchen") or the argument itself when it names
// a file. Built-ins live in plugins/sim/places/ (RIR_SIM_PLACES_DIR
// overrides).
StatusOr<std::string> ResolvePlacePath(const std::string& name_or_path);
std::vector<std::string> BuiltinPlaceNames();

}  // namespace rir::sim
