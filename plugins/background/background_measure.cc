// background_measure: builds a background model from the frames of one
// dataset (ground-truth poses, and ground-truth labels standing in for
// the propagated ones) and renders it into the frames of another (or other
// frames of the same one) at their true poses; prints the share of test
// pixels showing structure whose rendered depth is within --tol_m of the
// true depth (the goal: >= 97 % at 3 cm), the build time and the
// model's size. Peak memory: run it under /usr/bin/time -v.
//
//   build/bin/background_measure --train /work/pm/sim/kitchen-train \
//       --test /work/pm/sim/kitchen-test [--train_stride 1] [--test_stride 1]
//       [--train_first 0] [--train_last -1] [--test_first 0] [--test_last -1]
//       [--labels truth|none] [--unlabelled_is_structure]
//       [--resolution_m 0.02] [--pixel_stride 2] [--max_range_m 4.5]
//       [--min_depth_m 0] [--tol_m 0.03] [--bt out.bt]
//       [--load model.bt] [--splat_scale 1.2] [--clip 1] [--clip_margin 0]
//       [--faces 2]
// --clip 0: the nearest splat wins; 1: in-voxel hits first (default); 2: in-
// voxel hits only (no fill, for measuring)
// --load evaluates a model written earlier with --bt (no build).
// --faces 1: every pixel shows its leaf's front face (the majority's), 2:
// the face the camera is on (default).
//
// Structure pixels of a test frame: those whose true label is an unmovable
// instance of the test set's instance table (label 0 too with
// --unlabelled_is_structure); with --labels none every valid pixel.
// A dataset without an instance table (APC) has its labelled pixels taken
// as movable objects.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "engine/vision/io/dataset.h"
#include "engine/vision/place/background_eval.h"
#include "engine/vision/place/background_model.h"
#include "engine/vision/place/background_render.h"

namespace rir {
namespace {

struct Args {
  std::string train, test, labels = "truth", bt;
  int64_t train_first = 0, train_last = -1, train_stride = 1;
  int64_t test_first = 0, test_last = -1, test_stride = 1;
  BackgroundOptions model;
  double tol_m = 0.03;
  std::string load;  // a model written with --bt: skip the build
  double splat_scale = BackgroundRenderOptions().splat_scale;
  int clip = BackgroundRenderOptions().clip_to_voxel ? 1 : 0;
  double clip_margin = BackgroundRenderOptions().clip_margin;
  int faces = 2;  // 1: every pixel shows its leaf's front face
};

bool Parse(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--unlabelled_is_structure") {
      a->model.unlabelled_is_structure = true;
      continue;
    }
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (k == "--train")
      a->train = v;
    else if (k == "--test")
      a->test = v;
    else if (k == "--labels")
      a->labels = v;
    else if (k == "--bt")
      a->bt = v;
    else if (k == "--train_first")
      a->train_first = std::stoll(v);
    else if (k == "--train_last")
      a->train_last = std::stoll(v);
    else if (k == "--train_stride")
      a->train_stride = std::stoll(v);
    else if (k == "--test_first")
      a->test_first = std::stoll(v);
    else if (k == "--test_last")
      a->test_last = std::stoll(v);
    else if (k == "--test_stride")
      a->test_stride = std::stoll(v);
    else if (k == "--resolution_m")
      a->model.resolution_m = std::stod(v);
    else if (k == "--pixel_stride")
      a->model.pixel_stride = std::stoi(v);
    else if (k == "--max_range_m")
      a->model.max_range_m = std::stod(v);
    else if (k == "--min_depth_m")
      a->model.min_depth_m = std::stod(v);
    else if (k == "--load")
      a->load = v;
    else if (k == "--splat_scale")
      a->splat_scale = std::stod(v);
    else if (k == "--clip")
      a->clip = std::stoi(v);
    else if (k == "--clip_margin")
      a->clip_margin = std::stod(v);
    else if (k == "--tol_m")
      a->tol_m = std::stod(v);
    else if (k == "--faces")
      a->faces = std::stoi(v);
    else
      return false;
  }
  return !a->train.empty() && !a->test.empty() &&
         (a->labels == "truth" || a->labels == "none") &&
         (a->faces == 1 || a->faces == 2);
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
      .count();
}

int Evaluate(const Args& a, const BackgroundModel& model);

void Progress(int64_t done, int64_t total) {
  std::cerr << "built " << done << "/" << total << " frames\n";
}

int Run(const Args& a) {
  if (!a.load.empty()) {
    StatusOr<BackgroundModel> m = LoadBackground(
        a.load, a.load.substr(0, a.load.size() - 3) + "_labels.bin");
    if (!m.ok()) {
      std::cerr << m.status().ToString() << "\n";
      return 1;
    }
    std::printf("loaded %s: %s\n", a.load.c_str(),
                m->Summary().ToString().c_str());
    return Evaluate(a, *m);
  }
  DatasetOptions train_options;
  train_options.first = a.train_first;
  train_options.last = a.train_last;
  train_options.stride = a.train_stride;
  train_options.labels = a.labels == "truth";
  StatusOr<std::unique_ptr<DatasetReader>> train =
      OpenDataset(a.train, train_options);
  if (!train.ok()) {
    std::cerr << train.status().ToString() << "\n";
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  BackgroundBuildStats stats;
  StatusOr<BackgroundModel> model =
      BuildBackgroundFromDataset(**train, a.model, a.labels == "truth",
                                 "background_measure", &stats, &Progress);
  if (!model.ok()) {
    std::cerr << model.status().ToString() << "\n";
    return 1;
  }
  std::printf(
      "train %s: %lld images (%lld without labels), build %.1f s (%.1f s "
      "CPU)\n  %s\n",
      a.train.c_str(), static_cast<long long>(stats.images),
      static_cast<long long>(stats.without_labels), Seconds(t0), stats.cpu_s,
      model->Summary().ToString().c_str());
  if (!a.bt.empty()) {
    const std::string labels_path =
        a.bt.substr(0, a.bt.size() - 3) + "_labels.bin";
    Status s = model->Write(a.bt, labels_path);
    if (!s.ok()) {
      std::cerr << s.ToString() << "\n";
      return 1;
    }
  }
  return Evaluate(a, *model);
}

int Evaluate(const Args& a, const BackgroundModel& model) {
  DatasetOptions test_options;
  test_options.first = a.test_first;
  test_options.last = a.test_last;
  test_options.stride = a.test_stride;
  test_options.labels = a.labels == "truth";
  StatusOr<std::unique_ptr<DatasetReader>> test =
      OpenDataset(a.test, test_options);
  if (!test.ok()) {
    std::cerr << test.status().ToString() << "\n";
    return 1;
  }
  BackgroundRenderOptions render_options;
  render_options.splat_scale = a.splat_scale;
  render_options.clip_to_voxel = a.clip != 0;
  render_options.fill_outside_voxel = a.clip != 2;
  render_options.clip_margin = a.clip_margin;
  render_options.two_faces = a.faces == 2;
  StatusOr<RenderAgreement> r = MeasureRenderAgreement(
      model, **test, render_options, a.labels == "truth",
      a.model.unlabelled_is_structure, a.model.min_depth_m, a.tol_m);
  if (!r.ok()) {
    std::cerr << r.status().ToString() << "\n";
    return 1;
  }
  const int64_t farther = r->structure - r->agree - r->holes - r->nearer;
  std::printf(
      "test %s: %zu views, %lld structure pixels; depth within %.0f "
      "mm: %.2f %% (nothing rendered %.2f %%, rendered nearer %.2f "
      "%%, farther %.2f %%); render median %.2f ms (thread CPU)\n",
      a.test.c_str(), r->render_ms.size(), static_cast<long long>(r->structure),
      a.tol_m * 1000, 100 * r->Share(r->agree), 100 * r->Share(r->holes),
      100 * r->Share(r->nearer), 100 * r->Share(farther),
      r->render_ms.empty() ? 0.0 : r->render_ms[r->render_ms.size() / 2]);
  // Rendered-nearer pixels: the leaf drawn is of the true instance (the
  // same surface, too thick or noisy) or of another; and by how much
  // (under 6 cm: a voxel or two; more: a surface in front).
  std::printf(
      "  rendered nearer: %.2f %% of the pixels the true instance's leaves, "
      "%.2f %% another's; %.2f %% by more than 6 cm\n",
      100 * r->Share(r->nearer_same),
      100 * r->Share(r->nearer - r->nearer_same),
      100 * r->Share(r->nearer_far));
  // Labels where the depth agrees: the render's instance against the true
  // one (another instance: e.g. the other room's face of a shared wall).
  if (a.labels == "truth") {
    std::printf(
        "  where the depth agrees: the true instance %.2f %%, another "
        "%.2f %%, none %.2f %% of the pixels\n",
        100 * r->Share(r->label_same), 100 * r->Share(r->label_other),
        100 * r->Share(r->label_none));
  }
  return 0;
}

}  // namespace
}  // namespace rir

int main(int argc, char** argv) {
  rir::Args a;
  if (!rir::Parse(argc, argv, &a)) {
    std::cerr << "usage: background_measure --train DIR --test DIR [options]"
                 " (see the file comment)\n";
    return 2;
  }
  return rir::Run(a);
}
