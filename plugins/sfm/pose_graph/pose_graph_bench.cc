// The planar pose graph (OptimizePoseGraph) at tea-area scale: a
// synthetic robot tour with known truth, so the figure a run reports is the
// solver's own cost, not a replay that needs a 2-hour run first. The tour
// sweeps a 24 x 16 m floor in lanes 1 m apart, twice (the second sweep
// crosswise), 5 cm a frame; odometry between consecutive frames and loops
// between frames of different passes within 1.5 m, `loops_per_frame` of
// them per frame (4 here), every measurement with 1 cm / 0.3 deg noise. It starts
// from the chained odometry (drifted), as the gate's first stage does, and
// runs the default options (4 graduated rounds). Arg: frames.
//
// The sparse Cholesky of the solver spends most of its time in BLAS
// (dgemm, dsyrk in CHOLMOD's supernodes), so the BLAS that Debian's
// alternatives select matters; compare by running the binary with another
// one first on the library path, in the same session, e.g.
//   LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/atlas sfm_pose_graph_bench
//   sfm_pose_graph_bench   # the alternatives' choice (tools/setup.sh)
// Counters: edges, iterations (all rounds), ate_cm (RMSE to the truth).

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <vector>

#include "plugins/sfm/pipeline/bundle_adjustment.h"  // YawOf
#include "plugins/sfm/pose_graph/pose_graph.h"

namespace rir::sfm {
namespace {

struct Tour {
  std::vector<Pose2d> truth;
  std::vector<PoseGraphEdge> edges;
  std::vector<std::optional<Rigid3d>> start;
};

// Lanes 1 m apart over the floor, first along x, then along y.
std::vector<Pose2d> Sweep(int frames) {
  constexpr double kStepM = 0.05, kWidthM = 24, kDepthM = 16;
  std::vector<Pose2d> path;
  for (int sweep = 0; path.size() < static_cast<size_t>(frames); ++sweep) {
    const bool along_x = sweep % 2 == 0;
    const double len = along_x ? kWidthM : kDepthM;
    const int lanes = static_cast<int>(along_x ? kDepthM : kWidthM);
    for (int lane = 0; lane < lanes; ++lane) {
      const int dir = lane % 2 == 0 ? 1 : -1;
      for (double s = 0; s < len; s += kStepM) {
        const double u = dir > 0 ? s : len - s;
        const double yaw =
            along_x ? (dir > 0 ? 0 : M_PI) : (dir > 0 ? M_PI / 2 : -M_PI / 2);
        path.push_back(along_x ? Pose2d{u, lane + 0.0, yaw}
                               : Pose2d{lane + 0.0, u, yaw});
        if (path.size() == static_cast<size_t>(frames)) return path;
      }
    }
  }
  return path;
}

Tour MakeTour(int frames, int loops_per_frame) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise_m(0, 0.01);
  std::normal_distribution<double> noise_rad(0, 0.3 * M_PI / 180);
  Tour t;
  t.truth = Sweep(frames);
  auto noisy = [&](int a, int b) {
    const Rigid3d rel =
        t.truth[a].ToRigid3d(0).Inverse() * t.truth[b].ToRigid3d(0);
    return Pose2d{rel.translation.x() + noise_m(rng),
                  rel.translation.y() + noise_m(rng),
                  YawOf(rel.rotation) + noise_rad(rng)}
        .ToRigid3d(0);
  };
  for (int f = 1; f < frames; ++f) {
    t.edges.push_back(PoseGraphEdge{f - 1, f, noisy(f - 1, f), false, 1.0});
  }
  // Loops: per frame, `loops_per_frame` earlier frames at least 200 frames
  // back (another lane or pass) within 1.5 m, drawn from a 1 m grid.
  constexpr double kCellM = 1.0, kReachM = 1.5;
  auto cell = [&](double v) {
    return static_cast<int>(std::floor(v / kCellM));
  };
  std::map<std::pair<int, int>, std::vector<int>> grid;
  std::vector<int> near;
  for (int f = 0; f < frames; ++f) {
    const Pose2d& p = t.truth[f];
    near.clear();
    for (int i = cell(p.x_m) - 2; i <= cell(p.x_m) + 2; ++i) {
      for (int j = cell(p.y_m) - 2; j <= cell(p.y_m) + 2; ++j) {
        auto it = grid.find({i, j});
        if (it == grid.end()) continue;
        for (int g : it->second) {
          const double dx = t.truth[g].x_m - p.x_m, dy = t.truth[g].y_m - p.y_m;
          if (f - g >= 200 && dx * dx + dy * dy <= kReachM * kReachM) {
            near.push_back(g);
          }
        }
      }
    }
    for (int k = 0; k < loops_per_frame && !near.empty(); ++k) {
      const int g =
          near[std::uniform_int_distribution<size_t>(0, near.size() - 1)(rng)];
      t.edges.push_back(PoseGraphEdge{g, f, noisy(g, f), true, 1.0});
    }
    grid[{cell(p.x_m), cell(p.y_m)}].push_back(f);
  }
  // The start: odometry chained from the first frame's true pose.
  t.start.resize(frames);
  t.start[0] = t.truth[0].ToRigid3d(0);
  for (int f = 1; f < frames; ++f) {
    t.start[f] = *t.start[f - 1] * t.edges[f - 1].base_a_from_base_b;
  }
  return t;
}

void BM_PlanarPoseGraph(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  const Tour tour = MakeTour(frames, 4);
  PoseGraphOptions o;
  o.num_threads = 2;
  PoseGraphSummary summary;
  double ate_m = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<std::optional<Rigid3d>> poses = tour.start;
    state.ResumeTiming();
    auto s = OptimizePoseGraph(o, tour.edges, {0}, &poses);
    if (!s.ok()) {
      state.SkipWithError(s.status().ToString().c_str());
      return;
    }
    summary = *s;
    double sum = 0;
    for (int f = 0; f < frames; ++f) {
      sum += (poses[f]->translation.head<2>() -
              Eigen::Vector2d(tour.truth[f].x_m, tour.truth[f].y_m))
                 .squaredNorm();
    }
    ate_m = std::sqrt(sum / frames);
  }
  state.counters["edges"] = summary.num_edges;
  state.counters["iterations"] = summary.iterations;
  state.counters["ate_cm"] = 100 * ate_m;
}

BENCHMARK(BM_PlanarPoseGraph)
    ->Arg(5000)
    ->Arg(21000)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
}  // namespace rir::sfm

BENCHMARK_MAIN();
