// BuildScene: the triangle mesh of rooms and objects, materials, instances.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

#include "plugins/sim/scene.h"

namespace rir::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector3f;

class MeshBuilder {
 public:
  explicit MeshBuilder(Scene* scene) : scene_(scene) {}

  // Material index of `spec`, baked once per distinct look (twins share).
  StatusOr<int> MaterialOf(const TextureSpec& spec) {
    const auto key = std::make_tuple(spec.recipe, spec.color.x(), spec.color.y(),
                                     spec.color.z(), spec.color2.has_value(),
                                     spec.color2.value_or(Vector3d::Zero()).x(),
                                     spec.seed);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    RIR_ASSIGN_OR_RETURN(Material m, BakeMaterial(spec));
    scene_->materials.push_back(std::move(m));
    const int index = static_cast<int>(scene_->materials.size()) - 1;
    cache_[key] = index;
    return index;
  }

  // A planar convex quad a,b,c,d (counter-clockwise about `normal`),
  // textured with u along a->b and v from d towards a: image rows grow
  // downwards, so on a wall the texture's top row is at the top and printed
  // text reads the right way up.
  void Quad(const Vector3d& a, const Vector3d& b, const Vector3d& c,
            const Vector3d& d, int32_t id, int material, double u0 = 0) {
    const Vector3d n = (b - a).cross(d - a).normalized();
    const Vector3d u = (b - a).normalized();
    const Vector3d v = u.cross(n);
    Tri(a, b, c, n, a - u * u0, u, v, id, material);
    Tri(a, c, d, n, a - u * u0, u, v, id, material);
  }
  void Tri(const Vector3d& a, const Vector3d& b, const Vector3d& c,
           const Vector3d& n, const Vector3d& o, const Vector3d& u,
           const Vector3d& v, int32_t id, int material) {
    Triangle t;
    t.v[0] = a.cast<float>();
    t.v[1] = b.cast<float>();
    t.v[2] = c.cast<float>();
    t.normal = n.cast<float>();
    t.tex_origin = o.cast<float>();
    t.tex_u = u.cast<float>();
    t.tex_v = v.cast<float>();
    t.instance_id = id;
    t.material = material;
    scene_->triangles.push_back(t);
  }

  void Box(const Eigen::Isometry3d& w, const Vector3d& size, int32_t id, int mat) {
    const Vector3d h = size / 2;
    auto p = [&](double x, double y, double z) {
      return w * Vector3d(x * h.x(), y * h.y(), z * h.z());
    };
    Quad(p(1, -1, -1), p(1, 1, -1), p(1, 1, 1), p(1, -1, 1), id, mat);      // +x
    Quad(p(-1, 1, -1), p(-1, -1, -1), p(-1, -1, 1), p(-1, 1, 1), id, mat);  // -x
    Quad(p(1, 1, -1), p(-1, 1, -1), p(-1, 1, 1), p(1, 1, 1), id, mat);      // +y
    Quad(p(-1, -1, -1), p(1, -1, -1), p(1, -1, 1), p(-1, -1, 1), id, mat);  // -y
    Quad(p(-1, -1, 1), p(1, -1, 1), p(1, 1, 1), p(-1, 1, 1), id, mat);      // +z
    Quad(p(-1, 1, -1), p(1, 1, -1), p(1, -1, -1), p(-1, -1, -1), id, mat);  // -z
  }

  void Cylinder(const Eigen::Isometry3d& w, const Vector3d& size, int32_t id,
                int mat) {
    const double rx = size.x() / 2, ry = size.y() / 2, hz = size.z() / 2;
    const int n = std::max(12, std::min(32, static_cast<int>(std::max(rx, ry) * 120)));
    auto ring = [&](int k, double z) {
      const double a = 2 * M_PI * k / n;
      return w * Vector3d(rx * std::cos(a), ry * std::sin(a), z);
    };
    double arc = 0;
    const Vector3d top_c = w * Vector3d(0, 0, hz), bottom_c = w * Vector3d(0, 0, -hz);
    for (int k = 0; k < n; ++k) {
      const Vector3d a = ring(k, -hz), b = ring(k + 1, -hz);
      Quad(a, b, ring(k + 1, hz), ring(k, hz), id, mat, arc);
      arc += (b - a).norm();
      const Vector3d up = w.linear() * Vector3d::UnitZ();
      const Vector3d tu = w.linear() * Vector3d::UnitX();
      Tri(top_c, ring(k, hz), ring(k + 1, hz), up, top_c, tu, up.cross(tu), id, mat);
      Tri(bottom_c, ring(k + 1, -hz), ring(k, -hz), -up, bottom_c, tu,
          (-up).cross(tu), id, mat);
    }
  }

  void Begin(int32_t id) {
    range_.instance_id = id;
    range_.first = static_cast<int>(scene_->triangles.size());
  }
  void End() {
    range_.count = static_cast<int>(scene_->triangles.size()) - range_.first;
    if (range_.count == 0) return;
    Eigen::AlignedBox3f box;
    for (int i = range_.first; i < range_.first + range_.count; ++i) {
      for (const auto& v : scene_->triangles[i].v) box.extend(v);
    }
    range_.center = box.center();
    range_.radius = box.diagonal().norm() / 2;
    scene_->ranges.push_back(range_);
  }

 private:
  Scene* scene_;
  InstanceRange range_;
  std::map<std::tuple<std::string, double, double, double, bool, double, uint32_t>, int>
      cache_;
};

double Cross2(const Vector2d& a, const Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Ear clipping of a simple polygon (counter-clockwise). Returns index triples.
std::vector<std::array<int, 3>> Triangulate(const std::vector<Vector2d>& poly) {
  std::vector<int> idx(poly.size());
  for (size_t i = 0; i < poly.size(); ++i) idx[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> tris;
  int guard = 0;
  while (idx.size() > 3 && guard++ < 10000) {
    bool clipped = false;
    for (size_t i = 0; i < idx.size(); ++i) {
      const int a = idx[(i + idx.size() - 1) % idx.size()], b = idx[i],
                c = idx[(i + 1) % idx.size()];
      if (Cross2(poly[b] - poly[a], poly[c] - poly[b]) <= 1e-12) continue;
      bool inside = false;
      for (int p : idx) {
        if (p == a || p == b || p == c) continue;
        if (Cross2(poly[b] - poly[a], poly[p] - poly[a]) > 0 &&
            Cross2(poly[c] - poly[b], poly[p] - poly[b]) > 0 &&
            Cross2(poly[a] - poly[c], poly[p] - poly[c]) > 0) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      tris.push_back({a, b, c});
      idx.erase(idx.begin() + i);
      clipped = true;
      break;
    }
    if (!clipped) break;
  }
  if (idx.size() == 3) tris.push_back({idx[0], idx[1], idx[2]});
  return tris;
}

void AddInstance(Scene* scene, int32_t id, const std::string& category,
                 const std::string& status) {
  InstanceInfo info;
  info.id = id;
  info.category = category;
  info.movable = CategoryMovable(category);
  info.status = status;
  // Display colour: spread hues by a multiplicative hash of the id.
  const uint32_t h = static_cast<uint32_t>(id) * 2654435761u;
  info.color_bgr = cv::Vec3b(64 + (h >> 8) % 192, 64 + (h >> 16) % 192, 64 + (h >> 24) % 192);
  scene->instances.instances[id] = info;
  if (scene->category.size() <= static_cast<size_t>(id)) scene->category.resize(id + 1, 0);
  scene->category[id] = CategoryId(category);
}

}  // namespace

StatusOr<Scene> BuildScene(const Place& place, Phase phase) {
  Scene scene;
  scene.phase = phase;
  MeshBuilder mesh(&scene);
  const std::string structure_status = phase == Phase::kTest ? "static" : "";
  int32_t id = 0;
  for (const Room& room : place.rooms) {
    std::vector<Vector2d> poly = room.polygon_m;
    double area = 0;
    for (size_t i = 0; i < poly.size(); ++i) area += Cross2(poly[i], poly[(i + 1) % poly.size()]);
    if (area < 0) std::reverse(poly.begin(), poly.end());
    const double h = room.wall_height_m;
    RIR_ASSIGN_OR_RETURN(const int floor_mat, mesh.MaterialOf(room.floor));
    RIR_ASSIGN_OR_RETURN(const int ceil_mat, mesh.MaterialOf(room.ceiling));
    RIR_ASSIGN_OR_RETURN(const int wall_mat, mesh.MaterialOf(room.wall));
    const auto tris = Triangulate(poly);
    mesh.Begin(++id);
    AddInstance(&scene, id, "floor", structure_status);
    for (const auto& t : tris) {
      auto p = [&](int k, double z) { return Vector3d(poly[t[k]].x(), poly[t[k]].y(), z); };
      mesh.Tri(p(0, 0), p(1, 0), p(2, 0), Vector3d::UnitZ(), Vector3d::Zero(),
               Vector3d::UnitX(), Vector3d::UnitY(), id, floor_mat);
    }
    mesh.End();
    mesh.Begin(++id);
    AddInstance(&scene, id, "ceiling", structure_status);
    for (const auto& t : tris) {
      auto p = [&](int k) { return Vector3d(poly[t[k]].x(), poly[t[k]].y(), h); };
      mesh.Tri(p(0), p(2), p(1), -Vector3d::UnitZ(), Vector3d::Zero(),
               Vector3d::UnitX(), -Vector3d::UnitY(), id, ceil_mat);
    }
    mesh.End();
    // Walls face into the room; openings on a wall cut a door-sized hole.
    for (size_t i = 0; i < poly.size(); ++i) {
      const Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
      const double len = (b - a).norm();
      const Vector2d dir = (b - a) / len;
      std::vector<std::pair<double, double>> holes;  // [s0, s1] along the wall
      std::vector<double> hole_top;
      for (const Opening& op : place.openings) {
        const double s = (op.center_m - a).dot(dir);
        const double off = std::abs(Cross2(dir, op.center_m - a));
        if (off < 0.05 && s > 0 && s < len) {
          holes.push_back({std::max(0.0, s - op.width_m / 2), std::min(len, s + op.width_m / 2)});
          hole_top.push_back(std::min(h, op.height_m));
        }
      }
      std::vector<size_t> order(holes.size());
      for (size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::sort(order.begin(), order.end(),
                [&](size_t x, size_t y) { return holes[x].first < holes[y].first; });
      mesh.Begin(++id);
      AddInstance(&scene, id, "wall", structure_status);
      auto piece = [&](double s0, double s1, double z0, double z1) {
        if (s1 - s0 < 1e-4 || z1 - z0 < 1e-4) return;
        auto p = [&](double s, double z) {
          const Vector2d q = a + dir * s;
          return Vector3d(q.x(), q.y(), z);
        };
        // Wound so the normal points into the room (left of a->b for a
        // counter-clockwise outline).
        mesh.Quad(p(s1, z0), p(s0, z0), p(s0, z1), p(s1, z1), id, wall_mat, len - s1);
      };
      double s = 0;
      for (size_t k : order) {
        piece(s, holes[k].first, 0, h);
        piece(holes[k].first, holes[k].second, hole_top[k], h);
        s = holes[k].second;
      }
      piece(s, len, 0, h);
      mesh.End();
    }
  }

  RIR_ASSIGN_OR_RETURN(scene.objects, LayOut(place, phase));
  // Test instance tables list removed objects too (not drawn).
  if (phase == Phase::kTest) {
    const int base = StructureInstanceCount(place);
    for (size_t i = 0; i < place.objects.size(); ++i) {
      const PlaceObject& o = place.objects[i];
      if (std::find(place.test.removed.begin(), place.test.removed.end(), o.id) !=
          place.test.removed.end()) {
        AddInstance(&scene, base + 1 + static_cast<int32_t>(i), o.model, "removed");
      }
    }
  }
  for (const PlacedObject& o : scene.objects) {
    AddInstance(&scene, o.instance_id, o.spec.model, o.status);
    std::vector<int> slot_materials;
    for (const TextureSpec& t : o.spec.textures) {
      RIR_ASSIGN_OR_RETURN(const int m, mesh.MaterialOf(t));
      slot_materials.push_back(m);
    }
    mesh.Begin(o.instance_id);
    for (const Part& part : o.parts) {
      const int slot = std::min<int>(part.material_slot, static_cast<int>(slot_materials.size()) - 1);
      const Eigen::Isometry3d w = o.world_from_object * part.object_from_part;
      if (part.shape == Part::Shape::kBox) {
        mesh.Box(w, part.size_m, o.instance_id, slot_materials[slot]);
      } else {
        mesh.Cylinder(w, part.size_m, o.instance_id, slot_materials[slot]);
      }
    }
    mesh.End();
  }
  RIR_ASSIGN_OR_RETURN(scene.lights, PhaseLights(place, phase, scene.objects));
  scene.ambient = static_cast<float>(
      phase == Phase::kTest ? place.test.ambient.value_or(place.ambient)
                            : place.ambient);
  return scene;
}

}  // namespace rir::sim
