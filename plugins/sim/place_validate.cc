// ValidatePlace: the checks that make a place file physically sensible.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "plugins/sim/place.h"
#include "plugins/sim/place_gen.h"
#include "plugins/sim/polygon2d.h"
#include "plugins/sim/scene.h"

namespace rir::sim {
namespace {

using Eigen::Vector2d;

double Cross(const Vector2d& a, const Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

bool SegmentsIntersect(const Vector2d& p1, const Vector2d& p2,
                       const Vector2d& q1, const Vector2d& q2) {
  const double d1 = Cross(q2 - q1, p1 - q1), d2 = Cross(q2 - q1, p2 - q1);
  const double d3 = Cross(p2 - p1, q1 - p1), d4 = Cross(p2 - p1, q2 - p1);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) &&
         std::abs(d1) + std::abs(d2) > 1e-12 &&
         std::abs(d3) + std::abs(d4) > 1e-12;
}

std::string At(const Place& place, int line) {
  return place.file + ":" + std::to_string(line) + ": ";
}

Status CheckRooms(const Place& place) {
  for (const Room& r : place.rooms) {
    const auto& p = r.polygon_m;
    const size_t n = p.size();
    for (size_t i = 0; i < n; ++i) {
      if ((p[i] - p[(i + 1) % n]).norm() < 1e-6) {
        return InvalidArgumentError(At(place, r.line) + "room '" + r.name +
                                    "': polygon point " + std::to_string(i) +
                                    " repeats the next one");
      }
      for (size_t j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // neighbours through the wrap
        if (SegmentsIntersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) {
          return InvalidArgumentError(
              At(place, r.line) + "room '" + r.name +
              "': polygon self-intersects (edge " + std::to_string(i) + "-" +
              std::to_string((i + 1) % n) + " crosses edge " +
              std::to_string(j) + "-" + std::to_string((j + 1) % n) + ")");
        }
      }
    }
  }
  return Status::Ok();
}

// Every corner of every part of `o` lies in some room, below its ceiling.
Status CheckInsideRooms(const Place& place, Phase phase,
                        const PlacedObject& o) {
  const ModelInfo* info = FindModel(o.spec.model);
  const double tol = info != nullptr && info->wall_mounted ? 0.08 : 0.02;
  for (const Part& part : o.parts) {
    const WorldBox box = PartBox(o, part);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner =
          box.world_from_box *
          Eigen::Vector3d((c & 1 ? 1 : -1) * box.half_m.x(),
                          (c & 2 ? 1 : -1) * box.half_m.y(),
                          (c & 4 ? 1 : -1) * box.half_m.z());
      bool inside = false;
      for (const Room& r : place.rooms) {
        if (SignedDistance(r.polygon_m, corner.head<2>()) < tol &&
            corner.z() < r.wall_height_m + 0.01) {
          inside = true;
        }
      }
      if (!inside) {
        std::ostringstream os;
        os << At(place, o.spec.line) << "object '" << o.spec.id << "' ("
           << o.spec.model << ") is outside every room in the "
           << PhaseName(phase) << " phase: its corner (" << corner.x() << ", "
           << corner.y() << ", " << corner.z() << ") m is in no room";
        return InvalidArgumentError(os.str());
      }
    }
  }
  return Status::Ok();
}

// Parts of a and b interpenetrate by more than 5 mm.
Status CheckPair(const Place& place, Phase phase, const PlacedObject& a,
                 const PlacedObject& b) {
  const double reach = a.spec.size_m.norm() + b.spec.size_m.norm();
  if ((a.world_from_object.translation() - b.world_from_object.translation())
          .norm() > reach) {
    return Status::Ok();
  }
  for (const Part& pa : a.parts) {
    for (const Part& pb : b.parts) {
      if (BoxesOverlap(PartBox(a, pa), PartBox(b, pb), 0.005)) {
        return InvalidArgumentError(
            At(place, std::max(a.spec.line, b.spec.line)) + "objects '" +
            a.spec.id + "' (line " + std::to_string(a.spec.line) + ") and '" +
            b.spec.id + "' (line " + std::to_string(b.spec.line) +
            ") overlap in the " + PhaseName(phase) + " phase");
      }
    }
  }
  return Status::Ok();
}

Status CheckObjects(const Place& place, Phase phase,
                    const std::vector<PlacedObject>& objects) {
  for (const PlacedObject& o : objects) {
    RIR_RETURN_IF_ERROR(CheckInsideRooms(place, phase, o));
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    for (size_t j = i + 1; j < objects.size(); ++j) {
      RIR_RETURN_IF_ERROR(CheckPair(place, phase, objects[i], objects[j]));
    }
  }
  return Status::Ok();
}

// Every opening is a door between rooms (or to the outside): its centre
// lies on a wall edge of some room and the hole fits inside that edge.
Status CheckOpenings(const Place& place) {
  for (const Opening& op : place.openings) {
    bool on_wall = false;
    for (const Room& r : place.rooms) {
      const size_t n = r.polygon_m.size();
      for (size_t i = 0; i < n; ++i) {
        const Vector2d a = r.polygon_m[i], b = r.polygon_m[(i + 1) % n];
        const double len = (b - a).norm();
        const Vector2d dir = (b - a) / len;
        const double s = (op.center_m - a).dot(dir);
        if (std::abs(Cross(dir, op.center_m - a)) < 0.05 &&
            s - op.width_m / 2 >= -1e-9 && s + op.width_m / 2 <= len + 1e-9) {
          on_wall = true;
        }
      }
    }
    if (!on_wall) {
      std::ostringstream os;
      os << At(place, op.line) << "opening at (" << op.center_m.x() << ", "
         << op.center_m.y() << ") m, " << op.width_m
         << " m wide, does not lie within a wall edge of any room";
      return InvalidArgumentError(os.str());
    }
  }
  return Status::Ok();
}

}  // namespace

Status CheckObjectFits(const Place& place, Phase phase,
                       const std::vector<PlacedObject>& objects, size_t index) {
  RIR_RETURN_IF_ERROR(CheckInsideRooms(place, phase, objects[index]));
  for (size_t j = 0; j < objects.size(); ++j) {
    if (j != index) {
      RIR_RETURN_IF_ERROR(CheckPair(place, phase, objects[index], objects[j]));
    }
  }
  return Status::Ok();
}

Status ValidatePlace(const Place& place) {
  RIR_RETURN_IF_ERROR(CheckRooms(place));
  RIR_RETURN_IF_ERROR(CheckOpenings(place));
  std::set<std::string> ids;
  auto unique = [&](const PlaceObject& o) -> Status {
    if (!ids.insert(o.id).second) {
      return InvalidArgumentError(At(place, o.line) + "object id '" + o.id +
                                  "' is used twice");
    }
    return Status::Ok();
  };
  for (const PlaceObject& o : place.objects) RIR_RETURN_IF_ERROR(unique(o));
  for (const PlaceObject& o : place.test.added) RIR_RETURN_IF_ERROR(unique(o));
  for (const auto& m : place.test.moved) {
    if (place.FindObject(m.id) == nullptr) {
      return InvalidArgumentError(At(place, m.line) + "test_changes.moved: '" +
                                  m.id + "' is not an object of the place");
    }
  }
  for (size_t i = 0; i < place.test.removed.size(); ++i) {
    const int line =
        i < place.test.removed_lines.size() ? place.test.removed_lines[i] : 0;
    if (place.FindObject(place.test.removed[i]) == nullptr) {
      return InvalidArgumentError(At(place, line) + "test_changes.removed: '" +
                                  place.test.removed[i] +
                                  "' is not an object of the place");
    }
  }
  // An object takes part in one change at most.
  std::map<std::string, std::string> change_of;
  for (const auto& m : place.test.moved) change_of[m.id] = "moved";
  for (const std::string& r : place.test.removed) change_of[r] = "removed";
  auto one_change = [&](const std::string& id, int line,
                        const std::string& what) -> Status {
    if (place.FindObject(id) == nullptr) {
      return InvalidArgumentError(At(place, line) + "test_changes." + what +
                                  ": '" + id +
                                  "' is not an object of the place");
    }
    auto [it, fresh] = change_of.emplace(id, what);
    if (!fresh) {
      return InvalidArgumentError(At(place, line) + "test_changes." + what +
                                  ": '" + id + "' is already " + it->second);
    }
    return Status::Ok();
  };
  for (const auto& w : place.test.swapped) {
    if (w.a == w.b) {
      return InvalidArgumentError(At(place, w.line) +
                                  "test_changes.swapped: '" + w.a +
                                  "' cannot swap with itself");
    }
    RIR_RETURN_IF_ERROR(one_change(w.a, w.line, "swapped"));
    RIR_RETURN_IF_ERROR(one_change(w.b, w.line, "swapped"));
  }
  for (const auto& o : place.test.opened) {
    RIR_RETURN_IF_ERROR(one_change(o.id, o.line, "opened"));
    const PlaceObject* door = place.FindObject(o.id);
    if (door->model != "door") {
      return InvalidArgumentError(At(place, o.line) + "test_changes.opened: '" +
                                  o.id + "' is a " + door->model +
                                  ", not a door");
    }
  }
  for (Phase phase : {Phase::kTrain, Phase::kTest}) {
    RIR_ASSIGN_OR_RETURN(const std::vector<PlacedObject> objects,
                         LayOut(place, phase));
    RIR_RETURN_IF_ERROR(CheckObjects(place, phase, objects));
    RIR_RETURN_IF_ERROR(PhaseLights(place, phase, objects).status());
  }
  return Status::Ok();
}

}  // namespace rir::sim
