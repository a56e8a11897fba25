#include "engine/vision/rig_sequence_writer.h"

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/runtime/report.h"
#include "engine/vision/image_io.h"
#include "engine/vision/instance_io.h"
#include "engine/vision/rig_io.h"
#include "engine/vision/trajectory_io.h"

namespace rir {
namespace fs = std::filesystem;

std::string TickFileStem(int64_t tick) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(tick));
  return buf;
}

StatusOr<std::unique_ptr<RigSequenceWriter>> RigSequenceWriter::Create(
    const std::string& path, const Rig& rig, const std::optional<Rig>& true_rig,
    const RigSequenceWriterOptions& options) {
  Status check = CheckRig(rig);
  if (!check.ok()) return check.WithContext(path + "/rig.yaml");
  if (true_rig && true_rig->cameras.size() != rig.cameras.size()) {
    return InvalidArgumentError(path +
                                ": the ground-truth rig must have as many "
                                "cameras as the rig");
  }
  if (options.flush_every < 1) {
    return InvalidArgumentError(path + ": flush_every must be >= 1");
  }
  std::error_code ec;
  if (!options.overwrite && fs::exists(fs::path(path) / "rig.yaml", ec)) {
    return AlreadyExistsError(path +
                              " already holds a rig sequence (rig.yaml); "
                              "choose another folder or allow overwriting");
  }
  fs::create_directories(path, ec);
  if (ec) {
    return NotFoundError(path + ": cannot create folder: " + ec.message());
  }
  std::unique_ptr<RigSequenceWriter> writer(new RigSequenceWriter());
  writer->path_ = path;
  writer->rig_ = rig;
  writer->options_ = options;
  RIR_RETURN_IF_ERROR(WriteRigYaml(rig, path + "/rig.yaml"));
  if (true_rig) {
    RIR_RETURN_IF_ERROR(
        WriteRigYaml(*true_rig, path + "/rig_groundtruth.yaml"));
  } else {
    fs::remove(fs::path(path) / "rig_groundtruth.yaml", ec);
  }
  // Optional files of an overwritten sequence would otherwise be taken for
  // this one's ground truth.
  fs::remove(fs::path(path) / "groundtruth.txt", ec);
  fs::remove(fs::path(path) / "instances.yaml", ec);
  // Start with an empty index so the folder is a valid (empty) sequence
  // from the beginning, and a stale index from an overwritten run is gone.
  RIR_RETURN_IF_ERROR(writer->WriteIndexFiles());
  return writer;
}

Status RigSequenceWriter::WriteInstances(const InstanceTable& table) {
  return WriteInstanceTable(table, path_ + "/instances.yaml");
}

Status RigSequenceWriter::Write(const RigFrame& frame) {
  const int64_t tick = frames_written();
  const std::string where = path_ + ": frame " + std::to_string(tick) +
                            " (input tick " + std::to_string(frame.tick) + ")";
  if (frame.images.size() != rig_.cameras.size()) {
    return InvalidArgumentError(
        where + ": has " + std::to_string(frame.images.size()) +
        " images, the rig has " + std::to_string(rig_.cameras.size()) +
        " cameras");
  }
  if (!stamps_.empty() && !(frame.timestamp_s > stamps_.back())) {
    return InvalidArgumentError(where + ": timestamp " +
                                std::to_string(frame.timestamp_s) +
                                " is not after the previous frame's");
  }
  const std::string stem = TickFileStem(tick) + ".png";
  // Check every image first, so a bad frame writes nothing.
  for (size_t c = 0; c < rig_.cameras.size(); ++c) {
    const Camera& cam = rig_.cameras[c];
    const RgbdImage& image = frame.images[c];
    if (image.color.cols != cam.width || image.color.rows != cam.height ||
        image.depth.size() != image.color.size()) {
      return InvalidArgumentError(
          where + ": camera " + cam.name + " images are " +
          std::to_string(image.color.cols) + "x" +
          std::to_string(image.color.rows) + " (depth " +
          std::to_string(image.depth.cols) + "x" +
          std::to_string(image.depth.rows) + "), the rig says " +
          std::to_string(cam.width) + "x" + std::to_string(cam.height));
    }
  }
  // PNG encoding dominates writing a simulated sequence (perf: ~46 % of
  // `rir sim`), so the 2-3 images per camera are encoded and written in
  // parallel on OpenCV's thread pool. Each job writes its own file; the
  // first failure in camera order is returned.
  struct Job {
    int kind;  // 0 colour, 1 depth, 2 labels
    size_t camera;
  };
  std::vector<Job> jobs;
  for (size_t c = 0; c < rig_.cameras.size(); ++c) {
    jobs.push_back({0, c});
    jobs.push_back({1, c});
    if (options_.write_labels && c < frame.labels.size() && frame.labels[c]) {
      jobs.push_back({2, c});
    }
  }
  std::vector<Status> results(jobs.size());
  cv::parallel_for_(
      cv::Range(0, static_cast<int>(jobs.size())), [&](const cv::Range& range) {
        for (int j = range.start; j < range.end; ++j) {
          results[j] = WriteJob(frame, stem, jobs[j].kind, jobs[j].camera);
        }
      });
  for (const Status& status : results) RIR_RETURN_IF_ERROR(status);
  std::optional<Rigid3d> world_from_base = frame.world_from_base;
  if (!world_from_base && !frame.world_from_camera.empty() &&
      frame.world_from_camera[0]) {
    world_from_base = *frame.world_from_camera[0] *
                      rig_.cameras[0].base_from_camera.Inverse();
  }
  stamps_.push_back(frame.timestamp_s);
  if (world_from_base) {
    groundtruth_.entries.push_back({frame.timestamp_s, *world_from_base});
  }
  if (frames_written() % options_.flush_every == 0) return WriteIndexFiles();
  return Status::Ok();
}

Status RigSequenceWriter::WriteJob(const RigFrame& frame,
                                   const std::string& stem, int kind,
                                   size_t camera) const {
  const Camera& cam = rig_.cameras[camera];
  const RgbdImage& image = frame.images[camera];
  const std::string dir = path_ + "/" + cam.name;
  switch (kind) {
    case 0:
      return WriteColorImage(dir + "/color/" + stem, image.color);
    case 1:
      return WriteDepthImage(dir + "/depth/" + stem, image.depth,
                             rig_.depth_png_scale);
    default:
      return WriteLabelImage(path_ + "/labels/" + cam.name + "/" + stem,
                             frame.labels[camera]->ids);
  }
}

Status WriteFramesTxt(const std::vector<double>& stamps_s,
                      const std::string& path) {
  std::string frames = "# tick timestamp_s\n";
  char line[64];
  for (size_t i = 0; i < stamps_s.size(); ++i) {
    std::snprintf(line, sizeof(line), "%zu %.6f\n", i, stamps_s[i]);
    frames += line;
  }
  return WriteFileAtomically(path, frames);
}

Status WriteGroundTruthTxt(const Trajectory& world_from_base,
                           const std::string& path) {
  return WriteTumTrajectory(world_from_base, path,
                            "world_from_base, one pose per tick");
}

Status RigSequenceWriter::WriteIndexFiles() {
  RIR_RETURN_IF_ERROR(WriteFramesTxt(stamps_, path_ + "/frames.txt"));
  if (groundtruth_.entries.empty()) return Status::Ok();
  return WriteGroundTruthTxt(groundtruth_, path_ + "/groundtruth.txt");
}

Status RigSequenceWriter::Finish() { return WriteIndexFiles(); }

}  // namespace rir
