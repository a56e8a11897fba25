// The simulator on the demo place: paths, test changes, rendering
// consistency through the shared warp, determinism of the written files.
#include "plugins/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engine/vision/geometry/warp.h"
#include "plugins/sim/sim_output.h"

namespace rir::sim {
namespace {

Place Demo() {
  auto path = ResolvePlacePath("demo");
  EXPECT_TRUE(path.ok()) << path.status();
  auto place = LoadPlace(path.value());
  EXPECT_TRUE(place.ok()) << place.status();
  return place.value();
}

std::unique_ptr<Simulator> Make(Phase phase, bool noise, int w = 320,
                                int h = 240) {
  SimOptions opt;
  opt.phase = phase;
  opt.rig.width = w;
  opt.rig.height = h;
  if (!noise) opt.sensor = SensorOptions::Ideal();
  auto sim = Simulator::Create(Demo(), opt);
  EXPECT_TRUE(sim.ok()) << sim.status();
  return std::move(sim).value();
}

TEST(SimulatorTest, TrainingPathMovesAndTurns) {
  auto sim = Make(Phase::kTrain, false);
  const ScanPath& p = sim->path();
  ASSERT_GE(p.stops.size(), 4u);
  // Every move between consecutive route points is one 0.3 m lattice step.
  for (size_t i = 1; i < p.route.size(); ++i) {
    EXPECT_NEAR((p.route[i] - p.route[i - 1]).norm(), 0.3, 1e-9) << i;
  }
  // At each stop the frames turn exactly 720° in equal steps.
  std::vector<int> frames_at(p.stops.size(), 0);
  for (int s : p.stop_of_frame) ++frames_at[s];
  for (int n : frames_at) EXPECT_NEAR(n * p.angle_step_deg, 720.0, 1e-9);
  // Collision-free: every pose and every move is in free space.
  const FreeSpace free(sim->place(), sim->scene().objects,
                       sim->place().scan.clearance_m);
  for (const Pose2d& f : p.frames) EXPECT_TRUE(free.Free({f.x_m, f.y_m}));
  for (size_t i = 1; i < p.route.size(); ++i) {
    EXPECT_TRUE(free.SegmentFree(p.route[i - 1], p.route[i]));
  }
  // The rig clears every object part by the clearance radius.
  for (const PlacedObject& o : sim->scene().objects) {
    for (const Part& part : o.parts) {
      const WorldBox b = PartBox(o, part);
      for (const Pose2d& f : p.frames) {
        const Eigen::Vector3d local =
            b.world_from_box.inverse() *
            Eigen::Vector3d(f.x_m, f.y_m, b.world_from_box.translation().z());
        const bool inside = std::abs(local.x()) < b.half_m.x() &&
                            std::abs(local.y()) < b.half_m.y();
        EXPECT_FALSE(inside) << o.spec.id;
      }
    }
  }
}

TEST(SimulatorTest, TestPathIsSmoothAndOffTheTrainingGrid) {
  auto sim = Make(Phase::kTest, false);
  const ScanPath& p = sim->path();
  ASSERT_GE(p.frames.size(), 20u);
  const FreeSpace free(sim->place(), sim->scene().objects,
                       sim->place().scan.clearance_m);
  int on_grid = 0;
  for (size_t i = 0; i < p.frames.size(); ++i) {
    EXPECT_TRUE(free.Free({p.frames[i].x_m, p.frames[i].y_m})) << i;
    if (i > 0) {
      const double step = std::hypot(p.frames[i].x_m - p.frames[i - 1].x_m,
                                     p.frames[i].y_m - p.frames[i - 1].y_m);
      EXPECT_LT(step, 2.5 * sim->place().scan.test_step_m) << i;
    }
  }
  auto train = Make(Phase::kTrain, false);
  for (const Pose2d& f : p.frames) {
    for (const auto& s : train->path().stops)
      on_grid += std::hypot(f.x_m - s.x(), f.y_m - s.y()) < 0.01;
  }
  // Passing a stop by chance is fine; following the lattice is not.
  EXPECT_LE(on_grid, static_cast<int>(p.frames.size()) / 5);
}

TEST(SimulatorTest, TestChangesAppliedAndNewObjectsNeverInTraining) {
  auto train = Make(Phase::kTrain, false, 160, 120);
  auto test = Make(Phase::kTest, false, 160, 120);
  const Place& place = train->place();
  std::set<int32_t> new_ids;
  for (const auto& [id, info] : test->scene().instances.instances) {
    if (info.status == "new") new_ids.insert(id);
  }
  EXPECT_EQ(new_ids.size(), place.test.added.size());
  int removed = 0, moved = 0;
  for (const auto& [id, info] : test->scene().instances.instances) {
    removed += info.status == "removed";
    moved += info.status == "moved";
  }
  EXPECT_EQ(removed, static_cast<int>(place.test.removed.size()));
  // Swapped pairs and opened doors have moved too.
  EXPECT_EQ(moved, static_cast<int>(place.test.moved.size() +
                                    2 * place.test.swapped.size() +
                                    place.test.opened.size()));
  for (const auto& m : place.test.moved) {
    for (const PlacedObject& o : test->scene().objects) {
      if (o.spec.id == m.id) {
        EXPECT_NEAR(o.world_from_object.translation().x(), m.pose.xy_m.x(),
                    1e-9);
        EXPECT_NEAR(o.world_from_object.translation().y(), m.pose.xy_m.y(),
                    1e-9);
      }
    }
  }
  for (const PlacedObject& o : test->scene().objects) {
    EXPECT_EQ(std::count(place.test.removed.begin(), place.test.removed.end(),
                         o.spec.id),
              0);
  }
  // Training frames never show a new object's id; test frames do.
  int seen_new_in_test = 0;
  for (int64_t t = 0; t < train->NumFrames(); t += 3) {
    auto f = train->RenderFrame(t);
    ASSERT_TRUE(f.ok());
    for (const auto& l : f->labels) {
      for (auto it = l->ids.begin<int32_t>(); it != l->ids.end<int32_t>();
           ++it) {
        ASSERT_EQ(new_ids.count(*it), 0u)
            << "new object in training frame " << t;
      }
    }
  }
  for (int64_t t = 0; t < test->NumFrames(); t += 3) {
    auto f = test->RenderFrame(t);
    for (const auto& l : f->labels) {
      for (auto it = l->ids.begin<int32_t>(); it != l->ids.end<int32_t>();
           ++it) {
        seen_new_in_test += new_ids.count(*it);
      }
    }
  }
  EXPECT_GT(seen_new_in_test, 0);
}

// Warps camera c of frame a into the same camera of frame b with the GT
// poses and compares with what b rendered.
void WarpAgreement(const Simulator& sim, int64_t a, int64_t b, double depth_tol,
                   double* depth_ok, double* label_ok) {
  auto fa = sim.RenderFrame(a);
  auto fb = sim.RenderFrame(b);
  ASSERT_TRUE(fa.ok() && fb.ok());
  int overlap = 0, dgood = 0, lgood = 0;
  for (size_t c = 0; c < sim.true_rig().cameras.size(); ++c) {
    const Camera& cam = sim.true_rig().cameras[c];
    auto w = WarpRgbd(cam, *fa->world_from_camera[c], fa->images[c],
                      &*fa->labels[c], cam, *fb->world_from_camera[c]);
    ASSERT_TRUE(w.ok()) << w.status();
    const cv::Mat& target = fb->images[c].depth;
    for (int y = 0; y < target.rows; ++y) {
      for (int x = 0; x < target.cols; ++x) {
        const float zw = w->depth_m.at<float>(y, x),
                    zt = target.at<float>(y, x);
        if (zw <= 0 || zt <= 0) continue;
        ++overlap;
        dgood += std::abs(zw - zt) <= depth_tol * zt;
        lgood +=
            w->labels.at<int32_t>(y, x) == fb->labels[c]->ids.at<int32_t>(y, x);
      }
    }
  }
  ASSERT_GT(overlap, 1000);
  *depth_ok = static_cast<double>(dgood) / overlap;
  *label_ok = static_cast<double>(lgood) / overlap;
}

TEST(SimulatorTest, WarpedDepthAndLabelsAgreeWithRender) {
  auto ideal = Make(Phase::kTrain, false);
  double d = 0, l = 0;
  // The first frame, and the frame of the next stop (0.3 m away) whose yaw
  // is closest to it: a real baseline, large overlap.
  const ScanPath& p = ideal->path();
  int64_t b = -1;
  double best = 1e9;
  for (size_t i = 0; i < p.frames.size(); ++i) {
    const double dyaw = std::abs(
        std::remainder(p.frames[i].yaw_rad - p.frames[0].yaw_rad, 2 * M_PI));
    if (p.stop_of_frame[i] == 1 && dyaw < best) {
      best = dyaw;
      b = static_cast<int64_t>(i);
    }
  }
  ASSERT_GE(b, 0);
  WarpAgreement(*ideal, 0, b, 0.01, &d, &l);
  EXPECT_GE(d, 0.99);
  EXPECT_GE(l, 0.99);
  auto noisy = Make(Phase::kTrain, true);
  WarpAgreement(*noisy, 0, b, 0.05, &d, &l);
  EXPECT_GE(d, 0.90);
}

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SimulatorTest, SameSeedGivesIdenticalFiles) {
  namespace fs = std::filesystem;
  const fs::path root =
      fs::temp_directory_path() / ("rir_sim_det_" + std::to_string(::getpid()));
  fs::remove_all(root);
  SimOptions opt;
  opt.phase = Phase::kTest;
  opt.stride = 8;
  opt.rig.width = 160;
  opt.rig.height = 120;
  opt.seed = 5;
  for (const char* run : {"a", "b"}) {
    // Threads must not change bytes: run b renders two frames at once and
    // the cameras of each frame on two threads.
    opt.threads = run[0] == 'a' ? 1 : 2;
    auto sim = Simulator::Create(Demo(), opt);
    ASSERT_TRUE(sim.ok());
    OutputOptions oo;
    oo.threads = run[0] == 'a' ? 1 : 2;
    ASSERT_TRUE(WriteSimulation(**sim, (root / run).string(), oo).ok());
  }
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(root / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), root / "a");
    ASSERT_TRUE(fs::exists(root / "b" / rel)) << rel;
    EXPECT_EQ(ReadAll(e.path()), ReadAll(root / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 10);
  for (const char* f :
       {"rig.yaml", "rig_groundtruth.yaml", "groundtruth.txt", "instances.yaml",
        "place_mesh.ply", "top_view.png", "frames.txt"}) {
    EXPECT_TRUE(fs::exists(root / "a" / f)) << f;
  }
  EXPECT_NE(ReadAll(root / "a" / "rig.yaml"),
            ReadAll(root / "a" / "rig_groundtruth.yaml"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace rir::sim
