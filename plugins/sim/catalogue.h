#pragma once
// The catalogue of parametric models the place files refer to, and the
// category table (category -> movable flag).
//
// A model is built in its own object frame: origin at the centre of its
// footprint on the floor (or on its support), x forward (the side a person
// faces: doors of a cabinet, the screen of a monitor), y left, z up. Size is
// [depth x, width y, height z] in metres. Wall-mounted models (door, window,
// picture, whiteboard) are thin along x and face +x, so a place puts them
// with their back against a wall.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace rir::sim {

// One part of a model: an axis-aligned box or a z-aligned cylinder in the
// part frame `object_from_part` (centre of the part).
struct Part {
  enum class Shape { kBox, kCylinder };
  Shape shape = Shape::kBox;
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();  // cylinder: diameter x,y
  Eigen::Isometry3d object_from_part = Eigen::Isometry3d::Identity();
  int material_slot = 0;  // 0 main, 1 secondary, 2 accent (see ModelInfo)
};

struct ModelInfo {
  std::string name;      // also the category
  Eigen::Vector3d default_size_m;
  bool wall_mounted = false;  // thin along x, hung on a wall
  bool is_support = false;    // other objects may stand on its top
  // Texture recipe per material slot (texture.h), e.g. {"wood", "metal"}.
  std::vector<std::string> slot_recipes;
  // Default colours per slot (RGB, 0..1).
  std::vector<Eigen::Vector3d> slot_colors;
};

// Every model of the catalogue, sorted by name.
const std::vector<ModelInfo>& Catalogue();
// nullptr when `name` is not a model.
const ModelInfo* FindModel(const std::string& name);
// "bin, book, ..." for error messages.
std::string ModelNames();

// Category table: structure (wall, floor, ceiling, door, window) and
// built-ins (cabinet, counter, shelf, fridge, sink, whiteboard, picture) are
// unmovable; furniture and small objects are movable. Unknown -> movable.
bool CategoryMovable(const std::string& category);
// Stable small integer per category (1-based, 0 = none), for category maps.
int CategoryId(const std::string& category);
const std::vector<std::string>& CategoryNames();  // index = id - 1

// Parts of model `name` scaled to `size_m`. Fails on unknown model or a
// non-positive size.
StatusOr<std::vector<Part>> BuildModel(const std::string& name,
                                       const Eigen::Vector3d& size_m);

// Height of the surface objects stand on, in the object frame: the top of
// the model, or board `level` (0 = bottom board) of a shelf.
double SupportTopHeight(const std::string& name, const Eigen::Vector3d& size_m,
                        int level = -1);
// Number of boards of a shelf of this height (levels 0..n-1).
int ShelfLevels(const Eigen::Vector3d& size_m);

}  // namespace rir::sim
