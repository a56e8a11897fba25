#pragma once
// A place laid out for one phase: objects at their world poses (test-phase
// changes applied), instance ids, and the triangle mesh the renderer draws.
//
// Instance ids are stable across phases: structure first (per room: floor,
// ceiling, one per wall segment), then the place's objects in file order,
// then the test phase's new objects. A removed object keeps its id in the
// test instance table (status "removed") but is not in the mesh.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"
#include "plugins/sim/catalogue.h"
#include "plugins/sim/place.h"
#include "plugins/sim/texture.h"

namespace rir::sim {

enum class Phase { kTrain, kTest };
const char* PhaseName(Phase phase);

// One object at its world pose.
struct PlacedObject {
  PlaceObject spec;  // pose as used in this phase
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  std::vector<Part> parts;
  int32_t instance_id = 0;
  std::string status;  // static, moved, new (test); "" in training
};

// An oriented box in the world (a part, or a cylinder's bounding box).
struct WorldBox {
  Eigen::Isometry3d world_from_box;
  Eigen::Vector3d half_m;
};
WorldBox PartBox(const PlacedObject& object, const Part& part);
// True when the boxes overlap by more than `tolerance_m` (separating axes).
bool BoxesOverlap(const WorldBox& a, const WorldBox& b, double tolerance_m);

// The pose of `door` (thin along x, leaf along y, facing +x) turned open by
// `angle_deg` about the vertical edge at its back -y corner (+y for a
// negative angle), into the room it faces.
ObjectPose OpenedDoorPose(const PlaceObject& door, double angle_deg);

// Resolves supports and applies the phase's changes. Errors name the line
// of the object whose support is missing or forms a cycle.
StatusOr<std::vector<PlacedObject>> LayOut(const Place& place, Phase phase);

struct Triangle {
  Eigen::Vector3f v[3];    // world, metres, counter-clockwise seen from
                           // the side the normal points to
  Eigen::Vector3f normal;  // world, unit
  // Texture frame: uv_m = ((p - tex_origin)·tex_u, (p - tex_origin)·tex_v).
  Eigen::Vector3f tex_origin, tex_u, tex_v;
  int32_t instance_id = 0;
  int32_t material = 0;  // index into Scene::materials
};

// Bounding sphere of one instance's triangles, for view culling.
struct InstanceRange {
  int32_t instance_id = 0;
  int first = 0, count = 0;  // triangles [first, first + count)
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  float radius = 0;
};

struct SceneLight {
  Eigen::Vector3f position_m;
  float intensity = 1;
  Eigen::Vector3f color_bgr = Eigen::Vector3f::Ones();  // relative, ~1
};

// RGB of a black body at `kelvin` relative to 6500 K (what a camera's
// white balance is set for) with the same luminance; (1, 1, 1) for 0.
Eigen::Vector3d LightColorRgb(double kelvin);

// The place's own lights: its `lights`, or one per room 0.2 m below the
// ceiling at the room's centroid when it lists none (what test_changes'
// light indices refer to).
std::vector<Light> PlaceLights(const Place& place);

// The lights of `place` in `phase`: PlaceLights, with the test phase's changes
// (switched off, dimmed, recoloured, lamps added), plus daylight through
// every window of `objects` when the phase has any (a 6500 K light 0.6 m
// inside the window's centre). Errors name the line of a light change whose
// index is not a light.
StatusOr<std::vector<SceneLight>> PhaseLights(
    const Place& place, Phase phase, const std::vector<PlacedObject>& objects);

struct Scene {
  Phase phase = Phase::kTrain;
  std::vector<Triangle> triangles;
  std::vector<InstanceRange> ranges;
  std::vector<Material> materials;
  std::vector<SceneLight> lights;
  float ambient = 0.38f;  // the phase's ambient level (Place, TestChanges)
  InstanceTable instances;        // every id of this phase (incl. removed)
  std::vector<int32_t> category;  // instance id -> CategoryId (0 unknown)
  std::vector<PlacedObject> objects;
};

// Builds the scene of `place` in `phase`.
StatusOr<Scene> BuildScene(const Place& place, Phase phase);

// Number of structure instances (floor, ceiling, walls) of a place; object
// ids start after them.
int StructureInstanceCount(const Place& place);

}  // namespace rir::sim
