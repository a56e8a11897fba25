// Measures the object library on a dataset with ground truth (the place
// model's goals): builds the library from the ground-truth labels (standing in for
// propagated ones) and ground-truth poses (standing in for SfM), then
// reports per object the clusters and keypoints per cluster, the build
// time, cluster purity and surface accuracy:
//  - label purity: every observation of every cluster point has the
//    cluster's object as its ground-truth label (re-read from the member
//    images); with ground-truth labels as input this checks the merging
//    only (merges never cross instances by construction);
//  - geometric purity and accuracy (with --mesh, the simulator's
//    place_mesh.ply): the cluster's points brought to world by the TRUE
//    pose of the cluster's reference image; each point's nearest mesh
//    triangle must belong to the object (geometric purity), and the RMS
//    distance to the object's own triangles is the surface error. The mesh
//    is the true surface; depth images are noisy, so comparing with them
//    would measure the sensor, not the cluster.
//
//   measure_object_library DATASET [--stride N] [--mesh place_mesh.ply]
//                          [--out DIR] [--last N] [--min-inliers N]
//                          [--inlier-distance-m D] [--distinctive-ratio R]
// (--min-inliers sets min_cluster_points too, as the node's defaults do.)

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>
#include <tuple>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "engine/vision/io/dataset.h"
#include "engine/vision/place/object_library.h"

namespace rir {
namespace {

struct Mesh {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  std::vector<int> instance;
};

StatusOr<Mesh> ReadMesh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open");
  std::string line;
  int nv = 0, nf = 0;
  while (std::getline(in, line) && line != "end_header") {
    if (line.rfind("element vertex ", 0) == 0) nv = std::stoi(line.substr(15));
    if (line.rfind("element face ", 0) == 0) nf = std::stoi(line.substr(13));
  }
  Mesh m;
  for (int i = 0; i < nv; ++i) {
    float xyz[3];
    unsigned char rgb[3];
    in.read(reinterpret_cast<char*>(xyz), 12);
    in.read(reinterpret_cast<char*>(rgb), 3);
    m.v.emplace_back(xyz[0], xyz[1], xyz[2]);
  }
  for (int i = 0; i < nf; ++i) {
    unsigned char n = 0;
    in.read(reinterpret_cast<char*>(&n), 1);
    if (n != 3) return InvalidArgumentError(path + ": non-triangle face");
    int idx[3], inst = 0;
    in.read(reinterpret_cast<char*>(idx), 12);
    in.read(reinterpret_cast<char*>(&inst), 4);
    m.f.push_back({idx[0], idx[1], idx[2]});
    m.instance.push_back(inst);
  }
  if (!in) return InvalidArgumentError(path + ": truncated");
  return m;
}

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection).
double PointTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double Median(std::vector<int> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int Run(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: measure_object_library DATASET [--stride N] "
                 "[--mesh PLY] [--out DIR] [--last N]\n";
    return 2;
  }
  const std::string path = argv[1];
  DatasetOptions dopt;
  std::string mesh_path, out_dir;
  ObjectLibraryOptions lopt;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--stride") dopt.stride = std::stoi(argv[i + 1]);
    else if (a == "--mesh") mesh_path = argv[i + 1];
    else if (a == "--out") out_dir = argv[i + 1];
    else if (a == "--last") dopt.last = std::stoi(argv[i + 1]);
    else if (a == "--min-inliers") {
      lopt.clustering.pairwise.min_inliers = std::stoi(argv[i + 1]);
      lopt.min_cluster_points = lopt.clustering.pairwise.min_inliers;
    } else if (a == "--inlier-distance-m") {
      lopt.clustering.pairwise.ransac.max_error = std::stod(argv[i + 1]);
    } else if (a == "--distinctive-ratio") {
      lopt.clustering.distinctive_ratio = std::stod(argv[i + 1]);
    }
    else { std::cerr << "unknown option " << a << "\n"; return 2; }
  }
  auto reader = OpenDataset(path, dopt);
  if (!reader.ok()) { std::cerr << reader.status().ToString() << "\n"; return 1; }
  const DatasetReader& r = **reader;
  if (!r.instances()) { std::cerr << path << ": no instance table\n"; return 1; }
  const Rig& rig = r.true_rig();
  KeepImageBuffersInHeap();
  ObjectLibraryBuilder builder(*r.instances(), lopt);
  const auto t0 = std::chrono::steady_clock::now();
  std::map<ImageKey, Rigid3d> truth;
  for (int64_t i = 0; i < r.num_frames(); ++i) {
    auto frame = r.ReadFrame(i);
    if (!frame.ok()) { std::cerr << frame.status().ToString() << "\n"; return 1; }
    for (size_t c = 0; c < frame->images.size(); ++c) {
      if (!frame->labels[c] || !frame->world_from_camera[c]) continue;
      const ImageKey key{frame->tick, static_cast<int>(c)};
      truth[key] = *frame->world_from_camera[c];
      Status s = builder.AddImage(key, rig.cameras[c], truth[key],
                                  frame->images[c].color,
                                  frame->images[c].depth, frame->labels[c]->ids);
      if (!s.ok()) { std::cerr << s.ToString() << "\n"; return 1; }
    }
  }
  const double t_extract = std::chrono::duration<double>(
      std::chrono::steady_clock::now() - t0).count();
  auto lib = builder.Finish();
  if (!lib.ok()) { std::cerr << lib.status().ToString() << "\n"; return 1; }
  const double t_total = std::chrono::duration<double>(
      std::chrono::steady_clock::now() - t0).count();
  const ObjectLibraryBuildStats& st = builder.stats();
  std::cout << "dataset " << path << ": " << r.num_frames() << " frames (stride "
            << dopt.stride << "), " << st.images << " images, "
            << st.point_sets << " keypoint sets (" << st.small_sets
            << " small skipped), " << st.keypoints << " keypoints\n"
            << "build: " << t_extract << " s extraction + "
            << t_total - t_extract << " s clustering/statistics = " << t_total
            << " s; " << st.alignments << " alignments, " << st.merges
            << " merges, " << st.refused_by_pose
            << " refused (SfM contradicts), " << st.refused_repeated
            << " refused (repeated texture)\n";
  // Label purity: re-read each member image's ground-truth label.
  std::map<int64_t, std::vector<std::tuple<int, int, int, PointObservation>>>
      by_tick;  // tick -> (object, cluster, camera, observation)
  for (int o = 0; o < static_cast<int>(lib->objects.size()); ++o) {
    for (int k = 0; k < static_cast<int>(lib->objects[o].clusters.size()); ++k) {
      const ObjectCluster& c = lib->objects[o].clusters[k];
      for (const auto& obs : c.observations) {
        for (const PointObservation& ob : obs) {
          const ImageKey& key = c.members[ob.member].key;
          by_tick[key.tick].emplace_back(o, k, key.camera, ob);
        }
      }
    }
  }
  std::map<std::pair<int, int>, int> impure_obs;
  int64_t checked = 0;
  for (int64_t i = 0; i < r.num_frames(); ++i) {
    auto it = by_tick.find(i);
    if (it == by_tick.end()) continue;
    auto frame = r.ReadFrame(i);
    if (!frame.ok()) { std::cerr << frame.status().ToString() << "\n"; return 1; }
    for (const auto& [o, k, cam, ob] : it->second) {
      const cv::Mat& ids = frame->labels[cam]->ids;
      const int u = std::clamp(static_cast<int>(std::lround(ob.u_px)), 0, ids.cols - 1);
      const int v = std::clamp(static_cast<int>(std::lround(ob.v_px)), 0, ids.rows - 1);
      ++checked;
      if (ids.at<int32_t>(v, u) != lib->objects[o].id) ++impure_obs[{o, k}];
    }
  }
  std::optional<Mesh> mesh;
  if (!mesh_path.empty()) {
    auto m = ReadMesh(mesh_path);
    if (!m.ok()) { std::cerr << m.status().ToString() << "\n"; return 1; }
    mesh = std::move(*m);
  }
  int clusters = 0, pure = 0, geo_pure = 0, within5 = 0;
  std::vector<int> all_sizes;
  double worst_rms = 0;
  std::cout << "object  category           images clusters  points/cluster "
               "(median, min, max)  surface RMS mm (worst cluster)  look-alikes\n";
  for (int o = 0; o < static_cast<int>(lib->objects.size()); ++o) {
    const ObjectModel& obj = lib->objects[o];
    std::vector<int> sizes;
    double obj_worst = 0;
    for (int k = 0; k < static_cast<int>(obj.clusters.size()); ++k) {
      const ObjectCluster& c = obj.clusters[k];
      ++clusters;
      sizes.push_back(c.num_points());
      all_sizes.push_back(c.num_points());
      if (!impure_obs.count({o, k})) ++pure;
      if (!mesh) continue;
      const Rigid3d world_from_cluster = truth.at(c.members[0].key);
      double sum2 = 0;
      bool geometric = true;
      for (const Eigen::Vector3f& pc : c.points) {
        const Eigen::Vector3d p = world_from_cluster * pc.cast<double>();
        double best_any = 1e9, best_own = 1e9;
        int best_inst = 0;
        for (size_t f = 0; f < mesh->f.size(); ++f) {
          const auto& t = mesh->f[f];
          const double d = PointTriangle(p, mesh->v[t[0]], mesh->v[t[1]], mesh->v[t[2]]);
          if (d < best_any) best_any = d, best_inst = mesh->instance[f];
          if (mesh->instance[f] == obj.id) best_own = std::min(best_own, d);
        }
        sum2 += best_own * best_own;
        if (best_inst != obj.id && best_any + 1e-4 < best_own) geometric = false;
      }
      const double rms = std::sqrt(sum2 / std::max(1, c.num_points()));
      obj_worst = std::max(obj_worst, rms);
      worst_rms = std::max(worst_rms, rms);
      geo_pure += geometric;
      within5 += rms <= 0.005;
      if (rms > 0.005 || !geometric) {
        double z = 0;
        for (const Eigen::Vector3f& pc : c.points) z += pc.z();
        double worst_member = 0;
        for (const ClusterMember& m : c.members) {
          worst_member = std::max(
              worst_member, ((world_from_cluster * m.cluster_from_camera)
                                 .translation -
                             truth.at(m.key).translation)
                                .norm());
        }
        std::printf("  object %d cluster %d: %d points, %zu members (worst "
                    "member pose %.1f mm off), mean depth %.2f m, RMS %.2f "
                    "mm%s\n", obj.id, k, c.num_points(), c.members.size(),
                    worst_member * 1000, z / c.num_points(), rms * 1000,
                    geometric ? "" : ", nearest surface of another instance");
      }
    }
    std::string alikes;
    for (int32_t id : obj.look_alikes) alikes += std::to_string(id) + " ";
    std::printf("%6d  %-18s %6d %8zu  %6.0f %6d %6d              %8.2f                      %s\n",
                obj.id, obj.category.c_str(), obj.num_images, obj.clusters.size(),
                Median(sizes), *std::min_element(sizes.begin(), sizes.end()),
                *std::max_element(sizes.begin(), sizes.end()),
                mesh ? obj_worst * 1000 : -1.0, alikes.c_str());
  }
  std::cout << "clusters " << clusters << ", points per cluster median "
            << Median(all_sizes) << "; label purity " << pure << "/" << clusters
            << " clusters (" << checked << " observations checked)";
  if (mesh) {
    std::cout << "; geometric purity " << geo_pure << "/" << clusters
              << "; clusters within 5 mm RMS " << within5 << "/" << clusters
              << " (worst " << worst_rms * 1000 << " mm)";
  }
  std::cout << "\n";
  if (!out_dir.empty()) {
    lib->made_by = "measure_object_library";
    Status s = SaveObjectLibrary(*lib, out_dir);
    if (!s.ok()) { std::cerr << s.ToString() << "\n"; return 1; }
    std::cout << "saved to " << out_dir << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace rir

int main(int argc, char** argv) { return rir::Run(argc, argv); }
