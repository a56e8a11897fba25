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
// --clip 0: the nearest splat wins; 1: in-voxel hits first (default); 2: in-
// voxel hits only (no fill, for measuring)
// --load evaluates a model written earlier with --bt (no build).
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
#include <ctime>
#include <iostream>
#include <map>
#include <string>

#include "engine/vision/io/dataset.h"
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
    else
      return false;
  }
  return !a->train.empty() && !a->test.empty() &&
         (a->labels == "truth" || a->labels == "none");
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
      .count();
}

double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// Labels as the builder takes them: without an instance table every
// labelled pixel becomes instance 1, a movable "object".
cv::Mat BuilderLabels(const RigFrame& f, size_t c, bool has_table) {
  if (c >= f.labels.size() || !f.labels[c]) return cv::Mat();
  if (has_table) return f.labels[c]->ids;
  cv::Mat ids = f.labels[c]->ids.clone();
  ids.setTo(1, ids != 0);
  return ids;
}

int Evaluate(const Args& a, const BackgroundModel& model);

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
  const bool has_table = (*train)->instances().has_value();
  InstanceTable table = has_table ? *(*train)->instances() : InstanceTable();
  if (!has_table) table.instances[1] = InstanceInfo{1, "object", true, {}, ""};
  StatusOr<BackgroundBuilder> builder =
      BackgroundBuilder::Create(a.model, table);
  if (!builder.ok()) {
    std::cerr << builder.status().ToString() << "\n";
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuSeconds();
  int64_t no_labels = 0;
  for (int64_t i = 0; i < (*train)->num_frames(); ++i) {
    StatusOr<RigFrame> f = (*train)->ReadFrame(i);
    if (!f.ok()) {
      std::cerr << f.status().ToString() << "\n";
      return 1;
    }
    for (size_t c = 0; c < f->images.size(); ++c) {
      if (c >= f->world_from_camera.size() || !f->world_from_camera[c]) {
        continue;
      }
      cv::Mat ids;
      if (a.labels == "truth") {
        ids = BuilderLabels(*f, c, has_table);
        if (ids.empty()) {
          ++no_labels;
          continue;
        }
      }
      const Camera& cam = (*train)->rig().cameras[c];
      Status s = builder->Insert(cam, *f->world_from_camera[c],
                                 f->images[c].depth, f->images[c].color, ids);
      if (!s.ok()) {
        std::cerr << "frame " << i << ": " << s.ToString() << "\n";
        return 1;
      }
    }
    if ((i + 1) % 100 == 0) {
      std::cerr << "built " << i + 1 << "/" << (*train)->num_frames()
                << " frames, " << Seconds(t0) << " s\n";
    }
  }
  const BackgroundModel model = builder->Finish("background_measure");
  const double build_s = Seconds(t0);
  const double build_cpu_s = ThreadCpuSeconds() - cpu0;
  const BackgroundSummary summary = model.Summary();
  std::printf(
      "train %s: %lld images (%lld without labels), %lld rays, "
      "build %.1f s (%.1f s CPU)\n  %s\n",
      a.train.c_str(), static_cast<long long>(builder->images()),
      static_cast<long long>(no_labels),
      static_cast<long long>(builder->rays()), build_s, build_cpu_s,
      summary.ToString().c_str());
  if (!a.bt.empty()) {
    const std::string labels_path =
        a.bt.substr(0, a.bt.size() - 3) + "_labels.bin";
    Status s = model.Write(a.bt, labels_path);
    if (!s.ok()) {
      std::cerr << s.ToString() << "\n";
      return 1;
    }
  }

  return Evaluate(a, model);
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
  const std::optional<InstanceTable>& test_table = (*test)->instances();
  BackgroundRenderOptions render_options;
  render_options.splat_scale = a.splat_scale;
  render_options.clip_to_voxel = a.clip != 0;
  render_options.fill_outside_voxel = a.clip != 2;
  render_options.clip_margin = a.clip_margin;
  const BackgroundRenderer renderer(model, render_options);
  BackgroundRender out;
  int64_t structure = 0, agree = 0, holes = 0, nearer = 0;
  // Rendered-nearer pixels: the leaf drawn is of the true instance (the
  // same surface, too thick or noisy) or of another; and by how much
  // (under 6 cm: a voxel or two; more: a surface in front).
  int64_t nearer_same = 0, nearer_far = 0;
  std::vector<double> ms;
  for (int64_t i = 0; i < (*test)->num_frames(); ++i) {
    StatusOr<RigFrame> f = (*test)->ReadFrame(i);
    if (!f.ok()) {
      std::cerr << f.status().ToString() << "\n";
      return 1;
    }
    for (size_t c = 0; c < f->images.size(); ++c) {
      if (c >= f->world_from_camera.size() || !f->world_from_camera[c]) {
        continue;
      }
      const Camera& cam = (*test)->rig().cameras[c];
      // Thread CPU time: the machine may be shared.
      const double r0 = ThreadCpuSeconds();
      renderer.Render(cam, *f->world_from_camera[c], &out);
      ms.push_back((ThreadCpuSeconds() - r0) * 1000);
      const cv::Mat& depth = f->images[c].depth;
      const bool use_labels =
          a.labels == "truth" && c < f->labels.size() && f->labels[c];
      if (a.labels == "truth" && !use_labels) continue;
      for (int v = 0; v < depth.rows; ++v) {
        for (int u = 0; u < depth.cols; ++u) {
          const float d = depth.at<float>(v, u);
          if (!(d > 0) || d < a.model.min_depth_m) continue;
          if (use_labels) {
            const int32_t id = f->labels[c]->ids.at<int32_t>(v, u);
            bool is_structure = a.model.unlabelled_is_structure;
            if (id != 0) {
              const InstanceInfo* info =
                  test_table ? test_table->Find(id) : nullptr;
              is_structure = info != nullptr && !info->movable;
            }
            if (!is_structure) continue;
          }
          ++structure;
          const float r = out.depth.at<float>(v, u);
          if (std::abs(r - d) <= a.tol_m)
            ++agree;
          else if (r == 0)
            ++holes;
          else if (r < d) {
            ++nearer;
            if (use_labels && out.instance.at<int32_t>(v, u) ==
                                  f->labels[c]->ids.at<int32_t>(v, u)) {
              ++nearer_same;
            }
            if (d - r > 0.06f) ++nearer_far;
          }
        }
      }
    }
  }
  std::sort(ms.begin(), ms.end());
  std::printf(
      "test %s: %zu views, %lld structure pixels; depth within %.0f "
      "mm: %.2f %% (nothing rendered %.2f %%, rendered nearer %.2f "
      "%%, farther %.2f %%); render median %.2f ms (thread CPU)\n",
      a.test.c_str(), ms.size(), static_cast<long long>(structure),
      a.tol_m * 1000, 100.0 * agree / std::max<int64_t>(1, structure),
      100.0 * holes / std::max<int64_t>(1, structure),
      100.0 * nearer / std::max<int64_t>(1, structure),
      100.0 * (structure - agree - holes - nearer) /
          std::max<int64_t>(1, structure),
      ms.empty() ? 0.0 : ms[ms.size() / 2]);
  std::printf(
      "  rendered nearer: %.2f %% of the pixels the true instance's leaves, "
      "%.2f %% another's; %.2f %% by more than 6 cm\n",
      100.0 * nearer_same / std::max<int64_t>(1, structure),
      100.0 * (nearer - nearer_same) / std::max<int64_t>(1, structure),
      100.0 * nearer_far / std::max<int64_t>(1, structure));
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
