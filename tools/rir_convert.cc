// rir convert SRC DST — writes any readable dataset as a rig sequence.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

bool ParseInt(const std::string& text, int64_t* value) {
  char* end = nullptr;
  *value = std::strtoll(text.c_str(), &end, 10);
  return !text.empty() && *end == '\0';
}

// --label-rest: the pixels without a ground-truth label (or every pixel,
// without a label map) get `id`, except near a valid depth below
// min_depth_m (within 3 px: the gripper's edge). Pixels of invalid depth
// count too: a label map is dense where the sensor's depth is not (APC's
// registered depth keeps about one pixel in four), and an annotator draws
// the structure as one region, not as the depth's grid of dots.
void LabelRest(int32_t id, double min_depth_m, RigFrame* frame) {
  frame->labels.resize(frame->images.size());
  for (size_t c = 0; c < frame->images.size(); ++c) {
    const cv::Mat& depth = frame->images[c].depth;
    std::optional<LabelMap>& labels = frame->labels[c];
    if (!labels || labels->ids.empty()) {
      labels = LabelMap{cv::Mat::zeros(depth.size(), CV_32SC1)};
    }
    cv::Mat near = (depth > 0.0f) & (depth < min_depth_m);
    cv::dilate(near, near,
               cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
    for (int v = 0; v < depth.rows; ++v) {
      const uint8_t* n = near.ptr<uint8_t>(v);
      int32_t* l = labels->ids.ptr<int32_t>(v);
      for (int u = 0; u < depth.cols; ++u) {
        if (l[u] == 0 && !n[u]) l[u] = id;
      }
    }
  }
}

}  // namespace

int CmdConvert(int argc, char** argv) {
  std::vector<std::string> paths;
  std::string format = "auto", first = "0", last = "-1", stride = "1";
  std::vector<std::string> cameras;
  std::string label_rest, rest_min_depth = "0";
  bool overwrite = false, no_labels = false, quiet = false;
  ArgParser args("convert", "convert [options] SRC DST",
                 "Reads any supported dataset (rig sequence, TUM RGB-D, "
                 "7-Scenes/SUN3D frame folder, APC, ICL/Open3D) and writes it "
                 "as a rig sequence (design §5), with its ground truth. DST "
                 "is written aside and appears only when complete: a failure "
                 "leaves it as it was.");
  args.Option("format", "F", &format, "source format (default auto)");
  args.Option("first", "N", &first, "first frame (default 0)");
  args.Option("last", "N", &last, "last frame, inclusive (default -1: end)");
  args.Option("stride", "N", &stride, "every N-th frame (default 1)");
  args.Repeated("camera", "NAME", &cameras, "keep this camera (repeatable)");
  args.Flag("overwrite", &overwrite,
            "replace an existing rig sequence (once the new one is complete)");
  args.Flag("no-labels", &no_labels, "do not write ground-truth labels");
  args.Option("label-rest", "NAME", &label_rest,
              "give every pixel with valid depth and no ground-truth label "
              "a new unmovable instance NAME (the place's structure, which "
              "datasets such as APC and 7-Scenes leave unlabelled)");
  args.Option("rest-min-depth-m", "D", &rest_min_depth,
              "with --label-rest: only pixels at least D metres away (e.g. "
              "0.2 leaves out a gripper in front of the camera; default 0)");
  args.Flag("quiet", &quiet, "no progress line");
  args.Positionals("SRC DST", 2, 2, &paths, "source dataset, output folder");
  args.Epilog(
      "Example:\n  rir convert ../shared/data/real/7scenes-redkitchen-a "
      "/tmp/redkitchen\n");
  if (std::optional<int> code = args.Parse(argc, argv)) return *code;

  DatasetOptions options;
  if (!ParseInt(first, &options.first) || !ParseInt(last, &options.last) ||
      !ParseInt(stride, &options.stride)) {
    std::cerr << "rir convert: --first, --last and --stride take integers\n";
    return kExitUsage;
  }
  if (options.stride < 1) {
    std::cerr << "rir convert: --stride " << stride
              << ": must be at least 1 (every N-th frame)\n";
    return kExitUsage;
  }
  options.cameras = cameras;
  char* depth_end = nullptr;
  const double rest_min_depth_m =
      std::strtod(rest_min_depth.c_str(), &depth_end);
  if (rest_min_depth.empty() || *depth_end != '\0' ||
      !(rest_min_depth_m >= 0)) {
    std::cerr << "rir convert: --rest-min-depth-m " << rest_min_depth
              << ": expected a distance >= 0 in metres\n";
    return kExitUsage;
  }
  if (!label_rest.empty() && no_labels) {
    std::cerr << "rir convert: --label-rest writes labels; it cannot go with "
                 "--no-labels\n";
    return kExitUsage;
  }
  StatusOr<std::unique_ptr<DatasetReader>> reader =
      OpenDataset(paths[0], options, format);
  if (!reader.ok()) {
    std::cerr << "rir convert: " << reader.status() << "\n";
    return reader.status().code() == StatusCode::kNotFound ? kExitUsage
                                                           : kExitRunFailed;
  }
  const DatasetReader& r = **reader;
  RigSequenceWriterOptions write_options;
  write_options.overwrite = overwrite;
  write_options.write_labels = !no_labels;
  StatusOr<std::unique_ptr<RigSequenceWriter>> writer =
      RigSequenceWriter::Create(paths[1], r.rig(),
                                r.ground_truth().true_rig
                                    ? std::optional<Rig>(r.true_rig())
                                    : std::nullopt,
                                write_options);
  if (!writer.ok()) {
    std::cerr << "rir convert: " << writer.status()
              << (writer.status().code() == StatusCode::kAlreadyExists
                      ? " (--overwrite replaces it once the new one is whole)"
                      : "")
              << "\n";
    return kExitRunFailed;
  }
  std::optional<InstanceTable> instances = r.instances();
  int32_t rest_id = 0;
  if (!label_rest.empty()) {
    if (!instances) instances = InstanceTable{};
    rest_id = instances->instances.empty()
                  ? 1
                  : instances->instances.rbegin()->first + 1;
    InstanceInfo rest;
    rest.id = rest_id;
    rest.category = label_rest;
    rest.movable = false;
    rest.color_bgr = DefaultInstanceColor(rest_id);
    instances->instances[rest_id] = rest;
  }
  if (instances) {
    Status s = (*writer)->WriteInstances(*instances);
    if (!s.ok()) {
      std::cerr << "rir convert: " << s << "\n";
      return kExitRunFailed;
    }
  }
  const bool progress = !quiet && isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  const int64_t n = r.num_frames();
  for (int64_t i = 0; i < n; ++i) {
    StatusOr<RigFrame> frame = r.ReadFrame(i);
    if (frame.ok() && rest_id != 0)
      LabelRest(rest_id, rest_min_depth_m, &*frame);
    Status s = frame.ok() ? (*writer)->Write(*frame) : frame.status();
    if (!s.ok()) {
      // The writer removes the partial folder; DST stays as it was.
      writer->reset();
      std::cerr << "\nrir convert: " << s << "\n"
                << "rir convert: nothing written to " << paths[1] << "\n";
      return kExitRunFailed;
    }
    if (progress) {
      const double elapsed_s = std::chrono::duration<double>(
                                   std::chrono::steady_clock::now() - start)
                                   .count();
      const double rate = (i + 1) / std::max(elapsed_s, 1e-9);
      std::fprintf(stderr, "\r%lld/%lld frames, %.1f frames/s, ETA %.0f s   ",
                   static_cast<long long>(i + 1), static_cast<long long>(n),
                   rate, (n - i - 1) / rate);
    }
  }
  Status s = (*writer)->Finish();
  if (progress) std::fprintf(stderr, "\n");
  if (!s.ok()) {
    std::cerr << "rir convert: " << s << "\n";
    return kExitRunFailed;
  }
  std::printf("wrote %lld frames (%s, %zu camera%s) to %s\n",
              static_cast<long long>(n), r.format().c_str(),
              r.rig().cameras.size(), r.rig().cameras.size() == 1 ? "" : "s",
              paths[1].c_str());
  return kExitOk;
}

}  // namespace rir::cli
