// LayOut: supports, test-phase changes, world poses; and box overlap tests.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "plugins/sim/scene.h"

namespace rir::sim {

const char* PhaseName(Phase phase) {
  return phase == Phase::kTrain ? "train" : "test";
}

int StructureInstanceCount(const Place& place) {
  int n = 0;
  for (const Room& r : place.rooms)
    n += 2 + static_cast<int>(r.polygon_m.size());
  return n;
}

WorldBox PartBox(const PlacedObject& object, const Part& part) {
  return {object.world_from_object * part.object_from_part, part.size_m / 2};
}

bool BoxesOverlap(const WorldBox& a, const WorldBox& b, double tol) {
  const Eigen::Matrix3d ra = a.world_from_box.linear();
  const Eigen::Matrix3d rb = b.world_from_box.linear();
  const Eigen::Vector3d d =
      b.world_from_box.translation() - a.world_from_box.translation();
  // Separating axis theorem for two oriented boxes: the face normals of
  // both boxes and the cross products of their edges.
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < 3; ++i) {
    axes.push_back(ra.col(i));
    axes.push_back(rb.col(i));
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d c = ra.col(i).cross(rb.col(j));
      if (c.norm() > 1e-6) axes.push_back(c.normalized());
    }
  }
  for (const Eigen::Vector3d& axis : axes) {
    double pa = 0, pb = 0;
    for (int i = 0; i < 3; ++i) {
      pa += a.half_m[i] * std::abs(axis.dot(ra.col(i)));
      pb += b.half_m[i] * std::abs(axis.dot(rb.col(i)));
    }
    if (std::abs(axis.dot(d)) >= pa + pb - tol) return false;
  }
  return true;
}

namespace {

double DefaultWallHeight(const std::string& model) {
  if (model == "window") return 0.9;
  if (model == "picture") return 1.3;
  if (model == "whiteboard") return 0.9;
  return 0.0;
}

}  // namespace

ObjectPose OpenedDoorPose(const PlaceObject& door, double angle_deg) {
  const double d = door.size_m.x(), w = door.size_m.y();
  const double side = angle_deg >= 0 ? 1.0 : -1.0;
  const double a = -angle_deg * M_PI / 180;
  const Eigen::Vector2d corner(-d / 2, -side * w / 2);
  const Eigen::Vector2d to_centre(d / 2, side * w / 2);
  const Eigen::Vector2d local = corner + Eigen::Rotation2Dd(a) * to_centre;
  const double yaw = door.pose.yaw_deg * M_PI / 180;
  ObjectPose pose = door.pose;
  pose.xy_m = door.pose.xy_m + Eigen::Rotation2Dd(yaw) * local;
  pose.yaw_deg = door.pose.yaw_deg - angle_deg;
  return pose;
}

StatusOr<std::vector<PlacedObject>> LayOut(const Place& place, Phase phase) {
  const int base_id = StructureInstanceCount(place);
  std::vector<PlacedObject> out;
  std::map<std::string, size_t> index;
  std::set<std::string> removed(place.test.removed.begin(),
                                place.test.removed.end());
  // Where each moved object stands in the test phase: the listed moves,
  // swapped pairs (each takes the other's training pose) and opened doors.
  std::map<std::string, ObjectPose> test_pose;
  for (const auto& m : place.test.moved) test_pose[m.id] = m.pose;
  for (const auto& w : place.test.swapped) {
    const PlaceObject* a = place.FindObject(w.a);
    const PlaceObject* b = place.FindObject(w.b);
    if (a != nullptr && b != nullptr) {
      test_pose[w.a] = b->pose;
      test_pose[w.b] = a->pose;
    }
  }
  for (const auto& o : place.test.opened) {
    const PlaceObject* door = place.FindObject(o.id);
    if (door != nullptr) test_pose[o.id] = OpenedDoorPose(*door, o.angle_deg);
  }

  auto add = [&](const PlaceObject& spec, int32_t id,
                 const std::string& status) {
    PlacedObject o;
    o.spec = spec;
    o.instance_id = id;
    o.status = status;
    index[spec.id] = out.size();
    out.push_back(std::move(o));
  };
  for (size_t i = 0; i < place.objects.size(); ++i) {
    const PlaceObject& spec = place.objects[i];
    const int32_t id = base_id + 1 + static_cast<int32_t>(i);
    if (phase == Phase::kTrain) {
      add(spec, id, "");
    } else if (!removed.count(spec.id)) {
      auto it = test_pose.find(spec.id);
      if (it == test_pose.end()) {
        add(spec, id, "static");
      } else {
        PlaceObject copy = spec;
        copy.pose = it->second;
        add(copy, id, "moved");
      }
    }
  }
  if (phase == Phase::kTest) {
    for (size_t i = 0; i < place.test.added.size(); ++i) {
      add(place.test.added[i],
          base_id + 1 + static_cast<int32_t>(place.objects.size() + i), "new");
    }
  }

  // Base heights follow supports; depth-first with cycle detection.
  std::vector<int> state(out.size(), 0);  // 0 todo, 1 in progress, 2 done
  std::vector<double> z(out.size(), 0);
  std::function<Status(size_t)> resolve = [&](size_t i) -> Status {
    if (state[i] == 2) return Status::Ok();
    const PlaceObject& s = out[i].spec;
    const std::string where = place.file + ":" + std::to_string(s.line) + ": ";
    if (state[i] == 1) {
      return InvalidArgumentError(where + "object '" + s.id +
                                  "': supports form a cycle");
    }
    state[i] = 1;
    if (s.pose.z_m) {
      z[i] = *s.pose.z_m + (s.pose.on.empty() ? 0.0 : 0.0);
    } else if (!s.pose.on.empty()) {
      auto it = index.find(s.pose.on);
      if (it == index.end()) {
        return InvalidArgumentError(
            where + "object '" + s.id + "' stands on '" + s.pose.on +
            "', which is not an object of the " + PhaseName(phase) + " phase");
      }
      const PlaceObject& sup = out[it->second].spec;
      const ModelInfo* info = FindModel(sup.model);
      if (info == nullptr || !info->is_support) {
        return InvalidArgumentError(where + "object '" + s.id +
                                    "' stands on '" + sup.id + "', a " +
                                    sup.model + ", which cannot carry objects");
      }
      RIR_RETURN_IF_ERROR(resolve(it->second));
      z[i] =
          z[it->second] + SupportTopHeight(sup.model, sup.size_m, s.pose.level);
    } else {
      z[i] = DefaultWallHeight(s.model);
    }
    state[i] = 2;
    return Status::Ok();
  };
  for (size_t i = 0; i < out.size(); ++i) {
    RIR_RETURN_IF_ERROR(resolve(i));
    PlacedObject& o = out[i];
    o.world_from_object =
        Eigen::Translation3d(o.spec.pose.xy_m.x(), o.spec.pose.xy_m.y(), z[i]) *
        Eigen::AngleAxisd(o.spec.pose.yaw_deg * M_PI / 180,
                          Eigen::Vector3d::UnitZ());
    RIR_ASSIGN_OR_RETURN(o.parts, BuildModel(o.spec.model, o.spec.size_m));
  }
  // Twins take the look of their original.
  for (PlacedObject& o : out) {
    if (o.spec.twin_of.empty()) continue;
    // A twin of a twin looks like the first of the chain.
    const PlaceObject* original = place.FindObject(o.spec.twin_of);
    for (int depth = 0;
         original != nullptr && !original->twin_of.empty() && depth < 16;
         ++depth) {
      original = place.FindObject(original->twin_of);
    }
    if (original == nullptr) {
      return InvalidArgumentError(
          place.file + ":" + std::to_string(o.spec.line) + ": object '" +
          o.spec.id + "': twin_of '" + o.spec.twin_of + "' is not an object");
    }
    if (original->model != o.spec.model) {
      return InvalidArgumentError(place.file + ":" +
                                  std::to_string(o.spec.line) + ": object '" +
                                  o.spec.id + "' (" + o.spec.model +
                                  ") cannot be a twin of a " + original->model);
    }
    o.spec.textures = original->textures;
    o.spec.size_m = original->size_m;
    RIR_ASSIGN_OR_RETURN(o.parts, BuildModel(o.spec.model, o.spec.size_m));
  }
  return out;
}

}  // namespace rir::sim
