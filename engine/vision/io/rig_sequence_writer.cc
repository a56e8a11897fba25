#include "engine/vision/io/rig_sequence_writer.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "engine/runtime/report.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace fs = std::filesystem;

std::string TickFileStem(int64_t tick) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(tick));
  return buf;
}

namespace {

std::string ErrnoText(int err) {
  return std::error_code(err, std::generic_category()).message();
}

// `path` without a trailing separator or a last "." / ".." component, so
// that it names the folder itself (a rename target); empty for "/".
fs::path FolderName(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  if (p.filename() == "." || p.filename() == "..") {
    std::error_code ec;
    p = fs::absolute(p, ec).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
  }
  return p.has_filename() ? p : fs::path();
}

// A new empty sibling folder of `folder` named <folder><infix>XXXXXX
// (6 random letters). mkdir, unlike mkdtemp, gives it the permissions the
// umask allows, which the sequence keeps after the rename.
StatusOr<std::string> MakeSiblingFolder(const fs::path& folder,
                                        const std::string& infix) {
  static const char kLetters[] =
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::random_device random;
  std::string name;
  for (int attempt = 0; attempt < 100; ++attempt) {
    name = folder.string() + infix;
    for (int i = 0; i < 6; ++i) name += kLetters[random() % 62];
    if (::mkdir(name.c_str(), 0777) == 0) return name;
    if (errno != EEXIST) break;
  }
  return FailedPreconditionError(folder.string() + ": cannot create " + name +
                                 ": " + ErrnoText(errno));
}

// What is at the destination: nothing or an empty folder (fine), a rig
// sequence (fine with `overwrite`), anything else (refused).
Status CheckDestination(const fs::path& folder, const std::string& path,
                        bool overwrite) {
  std::error_code ec;
  const fs::file_status st = fs::status(folder, ec);
  if (st.type() == fs::file_type::not_found) return Status::Ok();
  if (ec) return FailedPreconditionError(path + ": " + ec.message());
  if (!fs::is_directory(st)) {
    return FailedPreconditionError(path + " exists and is not a folder");
  }
  if (fs::is_empty(folder, ec) && !ec) return Status::Ok();
  if (!fs::exists(folder / "rig.yaml", ec)) {
    return FailedPreconditionError(
        path +
        " is a folder that holds files but no rig sequence (no rig.yaml); "
        "a rig sequence is written into a new or empty folder");
  }
  if (!overwrite) {
    return AlreadyExistsError(path +
                              " already holds a rig sequence (rig.yaml); "
                              "choose another folder or allow overwriting");
  }
  return Status::Ok();
}

}  // namespace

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
  const fs::path folder = FolderName(path);
  if (folder.empty()) {
    return InvalidArgumentError("'" + path +
                                "' does not name a folder to write into");
  }
  RIR_RETURN_IF_ERROR(CheckDestination(folder, path, options.overwrite));
  std::error_code ec;
  if (folder.has_parent_path())
    fs::create_directories(folder.parent_path(), ec);
  if (ec) {
    return NotFoundError(path + ": cannot create folder " +
                         folder.parent_path().string() + ": " + ec.message());
  }
  std::unique_ptr<RigSequenceWriter> writer(new RigSequenceWriter());
  writer->path_ = folder.string();
  writer->rig_ = rig;
  writer->options_ = options;
  RIR_ASSIGN_OR_RETURN(writer->write_path_,
                       MakeSiblingFolder(folder, ".partial-"));
  // From here on the writer's destructor removes the partial folder.
  const std::string& dir = writer->write_path_;
  RIR_RETURN_IF_ERROR(WriteFileAtomically(
      dir + "/" + kUnfinishedMarker,
      "This rig sequence is still being written, or its writer stopped "
      "before finishing it; readers refuse it.\n"));
  RIR_RETURN_IF_ERROR(WriteRigYaml(rig, dir + "/rig.yaml"));
  if (true_rig) {
    RIR_RETURN_IF_ERROR(WriteRigYaml(*true_rig, dir + "/rig_groundtruth.yaml"));
  }
  return writer;
}

RigSequenceWriter::~RigSequenceWriter() {
  // After the move write_path_ is path_: the sequence stays.
  if (finished_ || keep_partial_ || write_path_.empty() ||
      write_path_ == path_) {
    return;
  }
  std::error_code ec;
  fs::remove_all(write_path_, ec);
}

Status RigSequenceWriter::WriteInstances(const InstanceTable& table) {
  return WriteInstanceTable(table, write_path_ + "/instances.yaml");
}

Status RigSequenceWriter::Write(const RigFrame& frame) {
  const int64_t tick = frames_written();
  if (finished_) {
    return FailedPreconditionError(path_ + ": Write after Finish");
  }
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
  return Status::Ok();
}

Status RigSequenceWriter::WriteJob(const RigFrame& frame,
                                   const std::string& stem, int kind,
                                   size_t camera) const {
  const Camera& cam = rig_.cameras[camera];
  const RgbdImage& image = frame.images[camera];
  const std::string dir = write_path_ + "/" + cam.name;
  switch (kind) {
    case 0:
      return WriteColorImage(dir + "/color/" + stem, image.color);
    case 1:
      return WriteDepthImage(dir + "/depth/" + stem, image.depth,
                             rig_.depth_png_scale);
    default:
      return WriteLabelImage(write_path_ + "/labels/" + cam.name + "/" + stem,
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
  RIR_RETURN_IF_ERROR(WriteFramesTxt(stamps_, write_path_ + "/frames.txt"));
  if (groundtruth_.entries.empty()) return Status::Ok();
  return WriteGroundTruthTxt(groundtruth_, write_path_ + "/groundtruth.txt");
}

Status RigSequenceWriter::MoveIntoPlace() {
  const fs::path folder(path_);
  std::error_code ec;
  if (write_path_ == path_) {  // moved by an earlier call
    fs::remove(folder / kUnfinishedMarker, ec);
    return ec ? FailedPreconditionError(path_ + ": cannot remove " +
                                        kUnfinishedMarker + ": " + ec.message())
              : Status::Ok();
  }
  const std::string kept = "; the complete sequence stays in " + write_path_ +
                           " (remove its " + kUnfinishedMarker +
                           " file to use it)";
  std::string aside;  // the old sequence, moved out of the way
  if (fs::exists(fs::symlink_status(folder, ec)) &&
      !(fs::is_directory(folder, ec) && fs::is_empty(folder, ec))) {
    // Checked by Create, but the folder may have changed since.
    Status check = CheckDestination(folder, path_, options_.overwrite);
    if (!check.ok()) return FailedPreconditionError(check.message() + kept);
    StatusOr<std::string> old = MakeSiblingFolder(folder, ".old-");
    if (!old.ok())
      return FailedPreconditionError(old.status().message() + kept);
    aside = *old;
    if (::rename(path_.c_str(), aside.c_str()) != 0) {
      const int err = errno;
      fs::remove(aside, ec);
      return FailedPreconditionError(path_ +
                                     ": cannot move the old sequence "
                                     "aside to " +
                                     aside + ": " + ErrnoText(err) + kept);
    }
  }
  if (::rename(write_path_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    if (!aside.empty()) (void)::rename(aside.c_str(), path_.c_str());
    return FailedPreconditionError(path_ + ": cannot move " + write_path_ +
                                   " into place: " + ErrnoText(err) + kept);
  }
  const std::string partial = write_path_;
  write_path_ = path_;
  if (!aside.empty()) fs::remove_all(aside, ec);
  fs::remove(folder / kUnfinishedMarker, ec);
  if (ec) {
    return FailedPreconditionError(path_ + ": cannot remove " +
                                   kUnfinishedMarker + " after moving " +
                                   partial + " into place: " + ec.message());
  }
  return Status::Ok();
}

Status RigSequenceWriter::Finish() {
  if (finished_) return Status::Ok();
  RIR_RETURN_IF_ERROR(WriteIndexFiles());
  Status moved = MoveIntoPlace();
  if (!moved.ok()) {
    keep_partial_ = write_path_ != path_;
    return moved;
  }
  finished_ = true;
  return Status::Ok();
}

}  // namespace rir
