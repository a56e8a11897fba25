#include "engine/vision/place/background_eval.h"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "engine/runtime/read_ahead.h"

namespace rir {
namespace {

double CpuSeconds(clockid_t clock) {
  timespec t;
  clock_gettime(clock, &t);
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

bool HasPose(const RigFrame& f, size_t c) {
  return c < f.world_from_camera.size() && f.world_from_camera[c];
}

}  // namespace

StatusOr<BackgroundModel> BuildBackgroundFromDataset(
    const DatasetReader& train, const BackgroundOptions& options,
    bool use_labels, const std::string& made_by, BackgroundBuildStats* stats,
    void (*progress)(int64_t done, int64_t total)) {
  const bool has_table = train.instances().has_value();
  InstanceTable table = has_table ? *train.instances() : InstanceTable();
  if (!has_table) table.instances[1] = InstanceInfo{1, "object", true, {}, ""};
  RIR_ASSIGN_OR_RETURN(BackgroundBuilder builder,
                       BackgroundBuilder::Create(options, table));
  BackgroundBuildStats local;
  const double cpu0 = CpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
  // A frame is read and its images' rays traced (Prepare) on a second
  // thread while this one applies the frame before (Apply), in order.
  struct Prepared {
    Status status;
    int64_t without_labels = 0;
    std::vector<BackgroundUpdate> updates;
  };
  const int64_t n = train.num_frames();
  ReadAhead<Prepared> ahead(n, 2, [&](int64_t i) {
    Prepared out;
    StatusOr<RigFrame> f = train.ReadFrame(i);
    if (!f.ok()) {
      out.status = f.status();
      return out;
    }
    for (size_t c = 0; c < f->images.size(); ++c) {
      if (!HasPose(*f, c)) continue;
      cv::Mat ids;
      if (use_labels) {
        ids = BuilderLabels(*f, c, has_table);
        if (ids.empty()) {
          ++out.without_labels;
          continue;
        }
      }
      StatusOr<BackgroundUpdate> u =
          builder.Prepare(train.rig().cameras[c], *f->world_from_camera[c],
                          f->images[c].depth, f->images[c].color, ids);
      if (!u.ok()) {
        out.status = u.status().WithContext(train.path() + " frame " +
                                            std::to_string(i));
        return out;
      }
      out.updates.push_back(std::move(*u));
    }
    return out;
  });
  for (int64_t i = 0; i < n; ++i) {
    Prepared p = ahead.Next();
    RIR_RETURN_IF_ERROR(p.status);
    local.without_labels += p.without_labels;
    for (BackgroundUpdate& u : p.updates) builder.Apply(std::move(u));
    if (progress != nullptr && (i + 1) % 100 == 0) progress(i + 1, n);
  }
  local.images = builder.images();
  BackgroundModel model = builder.Finish(made_by);
  local.cpu_s = CpuSeconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
  if (stats != nullptr) *stats = local;
  return model;
}

StatusOr<RenderAgreement> MeasureRenderAgreement(
    const BackgroundModel& model, const DatasetReader& test,
    const BackgroundRenderOptions& render_options, bool use_labels,
    bool unlabelled_is_structure, double min_depth_m, double tol_m) {
  const std::optional<InstanceTable>& table = test.instances();
  const BackgroundRenderer renderer(model, render_options);
  BackgroundRender out;
  RenderAgreement a;
  for (int64_t i = 0; i < test.num_frames(); ++i) {
    RIR_ASSIGN_OR_RETURN(const RigFrame f, test.ReadFrame(i));
    for (size_t c = 0; c < f.images.size(); ++c) {
      if (!HasPose(f, c)) continue;
      const bool labelled = use_labels && c < f.labels.size() && f.labels[c];
      if (use_labels && !labelled) continue;
      const double r0 = CpuSeconds(CLOCK_THREAD_CPUTIME_ID);
      renderer.Render(test.rig().cameras[c], *f.world_from_camera[c], &out);
      a.render_ms.push_back((CpuSeconds(CLOCK_THREAD_CPUTIME_ID) - r0) * 1000);
      const cv::Mat& depth = f.images[c].depth;
      for (int v = 0; v < depth.rows; ++v) {
        for (int u = 0; u < depth.cols; ++u) {
          const float d = depth.at<float>(v, u);
          if (!(d > 0) || d < min_depth_m) continue;
          const int32_t id = labelled ? f.labels[c]->ids.at<int32_t>(v, u) : 0;
          if (labelled) {
            bool is_structure = unlabelled_is_structure;
            if (id != 0) {
              const InstanceInfo* info = table ? table->Find(id) : nullptr;
              is_structure = info != nullptr && !info->movable;
            }
            if (!is_structure) continue;
          }
          ++a.structure;
          const float r = out.depth.at<float>(v, u);
          if (std::abs(r - d) <= tol_m) {
            ++a.agree;
            if (labelled) {
              const int32_t shown = out.instance.at<int32_t>(v, u);
              a.label_same += shown == id;
              a.label_other += shown != id && shown != 0;
              a.label_none += shown == 0 && id != 0;
            }
          } else if (r == 0) {
            ++a.holes;
          } else if (r < d) {
            ++a.nearer;
            if (labelled && out.instance.at<int32_t>(v, u) == id) {
              ++a.nearer_same;
            }
            if (d - r > 0.06f) ++a.nearer_far;
          }
        }
      }
    }
  }
  std::sort(a.render_ms.begin(), a.render_ms.end());
  return a;
}

}  // namespace rir
