// recognition/WriteTestRun — the outputs of a test run (collector):
//   OUTPUT/labels/<camera>/NNNNNN.png  uint16 ids of the place's instance
//                                      table, 0 = no label
//   OUTPUT/instances.yaml              the place's instance table
//   OUTPUT/trajectory.txt              refined world_from_base (TUM), the
//                                      place's world
//   OUTPUT/frames.jsonl                per frame (tick of the run and
//                                      sequence_index, the frame's index in
//                                      the test sequence): localisation
//                                      (inliers, confidence, flag and why,
//                                      error against ground truth when known),
//                                      recognised objects with their 6D
//                                      pose and evidence, pixel counts,
//                                      stage times
//   OUTPUT/test_report.json            the run's totals: localisation error
//                                      (median, worst), flagged frames,
//                                      annotation requests, median seconds
//                                      per stage per frame
//   OUTPUT/requests/                   the annotation requests as a task
//                                      bundle (pipeline/request_bundle.h),
//                                      when there are any; its ticks are
//                                      sequence indices
// ARTIFACTS are the records of labels/ and instances.yaml (for
// evaluation/LabelMetrics' PREDICTED_FILES); SUMMARY is one line of the
// localisation figures.

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "engine/runtime/node.h"
#include "engine/runtime/ports.h"
#include "engine/runtime/report.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/place/label_map_writer.h"
#include "plugins/recognition/pipeline/request_bundle.h"
#include "plugins/recognition/recognition_nodes.h"

namespace rir::recognition {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json PoseJson(const Rigid3d& p) {
  return {{"t", {p.translation.x(), p.translation.y(), p.translation.z()}},
          {"q_xyzw",
           {p.rotation.x(), p.rotation.y(), p.rotation.z(), p.rotation.w()}}};
}

class WriteTestRun : public Node {
 public:
  static constexpr CollectIn<TestFrameResult> kResults{
      "RESULTS", "labelled test frames (recognition/ConservativePropagation)"};
  static constexpr SideIn<Rig> kRig{"RIG", "the rig of the test frames"};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS",
      "records of OUTPUT/labels and OUTPUT/instances.yaml "
      "(evaluation/LabelMetrics' PREDICTED_FILES)"};
  static constexpr SideOut<std::string> kSummary{
      "SUMMARY", "one line: frames, flagged, localisation error"};

  static NodeContract Contract() {
    NodeContract c("recognition/WriteTestRun",
                   "Writes a test run's labels, trajectory, per-frame "
                   "records and report.");
    c.Input(kResults).Input(kRig);
    c.Output(kArtifacts.Spec().Artifacts({"labels", "instances"}));
    c.Output(kSummary);
    c.params.Path("place", "", "the place directory (its instance table)")
        .Required();
    c.params.Path("output_dir", "", "folder of the test run's outputs")
        .Required()
        .OutputFolder();
    c.params.Path("input", "",
                  "the test sequence (recorded as the requests' source)");
    return c;
  }

  // The output folder is checked (and claimed) before any frame is
  // processed: a wrong output_dir fails at once, not after the run.
  Status Open(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    std::vector<std::string> cameras;
    for (const Camera& c : rig->cameras) cameras.push_back(c.name);
    RIR_ASSIGN_OR_RETURN(
        LabelMapWriter writer,
        LabelMapWriter::Open(ctx.params().GetString("output_dir"), cameras,
                             "recognition/WriteTestRun", "output_dir"));
    writer_ = std::move(writer);
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    const std::string dir = ctx.params().GetString("output_dir");
    LabelMapWriter& writer = *writer_;
    RIR_ASSIGN_OR_RETURN(std::vector<const TestFrameResult*> results,
                         ctx.Input(kResults));
    StatusOr<std::shared_ptr<const TestPlace>> place =
        SharedTestPlace(ctx.params().GetString("place"));
    if (!place.ok()) return place.status().WithContext("param place");
    // Localisation error against ground truth, when the place's
    // ground-truth frame is known (TestPlace::place_from_truth).
    std::optional<Rigid3d> truth_from_place;
    if ((*place)->place_from_truth.ok()) {
      truth_from_place = (*place)->place_from_truth->Inverse();
    }
    const Rigid3d& base_from_camera0 =
        (*place)->keyframes.rig.cameras[0].base_from_camera;
    Trajectory trajectory;
    std::ostringstream lines;
    std::vector<double> err_m, err_deg, features_s, localize_s, warp_s,
        objects_s, propagate_s, total_s;
    // The test sequence's frame index of each run frame (the run may read
    // a range or a stride of it), by timestamp: requests and folds name
    // the sequence's frames.
    std::map<double, int64_t> index_of_stamp;
    const std::string input = ctx.params().GetString("input");
    if (!input.empty()) {
      StatusOr<std::unique_ptr<DatasetReader>> seq =
          OpenDataset(input, DatasetOptions{});
      if (!seq.ok()) return seq.status().WithContext("param input");
      for (int64_t i = 0; i < (*seq)->num_frames(); ++i) {
        index_of_stamp[(*seq)->timestamp_s(i)] = i;
      }
    }
    auto sequence_index = [&](const TestFrameResult& r) -> int64_t {
      auto it = index_of_stamp.lower_bound(r.timestamp_s - 1e-6);
      if (it != index_of_stamp.end() && it->first <= r.timestamp_s + 1e-6) {
        return it->second;
      }
      return index_of_stamp.empty() ? r.tick : -1;
    };
    int flagged = 0, beyond_5cm_unflagged = 0, request_frames = 0, regions = 0;
    std::vector<RequestView> requests;
    for (const TestFrameResult* r : results) {
      for (size_t c = 0; c < r->label_png.size(); ++c) {
        RIR_RETURN_IF_ERROR(writer.WriteEncoded(
            ImageKey{r->tick, static_cast<int>(c)}, r->label_png[c]));
      }
      const LocalizeResult& loc = r->localization;
      trajectory.entries.push_back({r->timestamp_s, loc.world_from_base});
      flagged += loc.flagged ? 1 : 0;
      nlohmann::json j = {{"tick", r->tick},
                          {"sequence_index", sequence_index(*r)},
                          {"timestamp_s", r->timestamp_s},
                          {"flagged", loc.flagged},
                          {"failure", loc.failure},
                          {"keypoints", loc.keypoints},
                          {"matches", loc.matches},
                          {"inliers", loc.inliers},
                          {"inliers_per_camera", loc.inliers_per_camera},
                          {"rmse_m", loc.rmse_m},
                          {"confidence", loc.confidence},
                          {"correction_m", loc.correction_m},
                          {"correction_deg", loc.correction_deg},
                          {"relocalized", loc.relocalized},
                          {"agreement", loc.agreement},
                          {"world_from_base", PoseJson(loc.world_from_base)},
                          {"pixels",
                           {{"background", r->background_pixels},
                            {"stayed", r->stayed_pixels},
                            {"objects", r->object_pixels},
                            {"unlabelled", r->unlabelled_pixels}}},
                          {"propagation",
                           {{"input", r->propagation.input_pixels},
                            {"hard", r->propagation.hard_pixels},
                            {"thin", r->propagation.thin_pixels},
                            {"specks", r->propagation.speck_pixels},
                            {"grown", r->propagation.grown_pixels},
                            {"output", r->propagation.output_pixels},
                            {"unlabelled", r->final_unlabelled_pixels}}},
                          {"seconds",
                           {{"features", r->features_s},
                            {"localize", r->localize_s},
                            {"warp", r->warp_s},
                            {"objects", r->objects_s},
                            {"propagate", r->propagate_s}}}};
      if (r->truth_world_from_camera0 && truth_from_place) {
        // Camera 0 is gauge-free (SfM fixes its mounting): compare its pose.
        const Rigid3d est =
            *truth_from_place * loc.world_from_base * base_from_camera0;
        const double e_m =
            (est.translation - r->truth_world_from_camera0->translation).norm();
        const double e_deg =
            RotationDistanceDeg(est, *r->truth_world_from_camera0);
        j["error_m"] = e_m;
        j["error_deg"] = e_deg;
        err_m.push_back(e_m);
        err_deg.push_back(e_deg);
        if (!loc.flagged && e_m > 0.05) ++beyond_5cm_unflagged;
      }
      nlohmann::json objects = nlohmann::json::array();
      for (const RecognizedObject& o : r->objects) {
        objects.push_back(
            {{"id", o.id},
             {"category", o.category},
             {"camera", o.camera},
             {"cluster", o.cluster},
             {"matches", o.matches},
             {"inliers", o.inliers},
             {"rmse_m", o.rmse_m},
             {"moved_m", o.moved_m},
             {"mask_pixels", o.mask_pixels},
             {"world_from_object", PoseJson(o.world_from_object)},
             {"now_from_training", PoseJson(o.now_from_training)}});
      }
      j["objects"] = std::move(objects);
      nlohmann::json reqs = nlohmann::json::array();
      for (const UnexplainedRegion& g : r->regions) {
        reqs.push_back(
            {{"camera", g.camera},
             {"box_px",
              {g.box_px.x, g.box_px.y, g.box_px.width, g.box_px.height}},
             {"pixels", g.pixels},
             {"free_pixels", g.free_pixels},
             {"request", g.request}});
        regions += g.request ? 1 : 0;
      }
      j["unexplained"] = std::move(reqs);
      if (std::any_of(r->regions.begin(), r->regions.end(),
                      [](const UnexplainedRegion& g) { return g.request; })) {
        ++request_frames;
      }
      for (size_t c = 0; c < r->request_color.size(); ++c) {
        if (r->request_color[c].empty()) continue;
        RequestView view;
        view.camera = (*place)->rig.cameras[c].name;
        view.tick = sequence_index(*r);
        if (view.tick < 0) {
          return InvalidArgumentError(
              "param input: " + input + " has no frame at timestamp " +
              std::to_string(r->timestamp_s) + " (run tick " +
              std::to_string(r->tick) + "): not the run's test sequence");
        }
        view.color = r->request_color[c];
        for (const UnexplainedRegion& g : r->regions) {
          if (g.camera == static_cast<int>(c) && g.request) {
            view.regions.push_back(g);
          }
        }
        requests.push_back(std::move(view));
      }
      lines << j.dump() << "\n";
      features_s.push_back(r->features_s);
      localize_s.push_back(r->localize_s);
      warp_s.push_back(r->warp_s);
      objects_s.push_back(r->objects_s);
      propagate_s.push_back(r->propagate_s);
      total_s.push_back(r->features_s + r->localize_s + r->warp_s +
                        r->objects_s + r->propagate_s);
    }
    // Propagation runs frames in parallel, so they may finish out of tick
    // order: the sorted finishing times' intervals are the rate, and their
    // median leaves out the first frames' wait for the pipeline to fill.
    std::vector<double> done_s, interval_s;
    for (const TestFrameResult* r : results) done_s.push_back(r->done_s);
    std::sort(done_s.begin(), done_s.end());
    for (size_t i = 1; i < done_s.size(); ++i) {
      interval_s.push_back(done_s[i] - done_s[i - 1]);
    }
    const double between_frames_s =
        interval_s.empty() ? 0.0 : Median(interval_s);
    RIR_RETURN_IF_ERROR(
        WriteFileAtomically(dir + "/frames.jsonl", lines.str()));
    RIR_RETURN_IF_ERROR(WriteTumTrajectory(
        trajectory, dir + "/trajectory.txt",
        "refined world_from_base of the test frames (recognition/Localize), "
        "the place's world"));
    nlohmann::json report = {
        {"frames", results.size()},
        {"flagged", flagged},
        {"requests",
         {{"frames", request_frames},
          {"views", requests.size()},
          {"regions", regions},
          {"bundle", requests.empty() ? "" : "requests"}}},
        {"median_seconds_per_frame",
         {{"features", Median(features_s)},
          {"localize", Median(localize_s)},
          {"warp", Median(warp_s)},
          {"objects", Median(objects_s)},
          {"propagate", Median(propagate_s)},
          {"total", Median(total_s)}}},
        {"median_seconds_between_frames", between_frames_s}};
    std::ostringstream summary;
    summary << results.size() << " frames, " << flagged << " flagged, "
            << request_frames << " annotation requests";
    if (!err_m.empty()) {
      const double worst = *std::max_element(err_m.begin(), err_m.end());
      report["localization_error"] = {
          {"frames", err_m.size()},
          {"median_m", Median(err_m)},
          {"median_deg", Median(err_deg)},
          {"worst_m", worst},
          {"worst_deg", *std::max_element(err_deg.begin(), err_deg.end())},
          {"unflagged_beyond_5cm", beyond_5cm_unflagged}};
      summary.setf(std::ios::fixed);
      summary.precision(2);
      summary << ", error median " << 100 * Median(err_m) << " cm / "
              << Median(err_deg) << " deg, worst " << 100 * worst << " cm";
    }
    summary.setf(std::ios::fixed);
    summary.precision(3);
    summary << ", " << Median(total_s) << " s/frame";
    if (!interval_s.empty()) {
      summary << " (one every " << between_frames_s << " s)";
    }
    std::set<std::string> categories;
    for (const auto& [id, info] : (*place)->instances.instances) {
      categories.insert(info.category);
    }
    std::vector<std::string> cameras;
    for (const Camera& c : (*place)->rig.cameras) cameras.push_back(c.name);
    RIR_RETURN_IF_ERROR(WriteRequestBundle(
        dir + "/requests", ctx.params().GetString("input"), cameras,
        std::vector<std::string>(categories.begin(), categories.end()),
        requests));
    RIR_RETURN_IF_ERROR(
        WriteFileAtomically(dir + "/test_report.json", report.dump(2) + "\n"));
    int64_t stale = 0;
    RIR_ASSIGN_OR_RETURN(ArtifactList files,
                         writer.Finish((*place)->instances, &stale));
    ctx.AddCounter("images", static_cast<double>(writer.written()));
    RIR_RETURN_IF_ERROR(ctx.Emit(kArtifacts, std::move(files)));
    return ctx.Emit(kSummary, summary.str());
  }

 private:
  std::optional<LabelMapWriter> writer_;  // opened in Open
};

}  // namespace

Status RegisterWriteTestRun(NodeRegistry& registry) {
  return registry.Register<WriteTestRun>();
}

}  // namespace rir::recognition
