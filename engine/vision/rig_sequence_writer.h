#pragma once
// Writes the rig sequence format of design §5:
//
//   SEQ/rig.yaml, [rig_groundtruth.yaml], frames.txt,
//   <camera>/color/NNNNNN.png, <camera>/depth/NNNNNN.png,
//   [groundtruth.txt], [labels/<camera>/NNNNNN.png], [instances.yaml]
//
// Frames get ticks 0, 1, 2, ... in the order they are written (the input's
// own ticks may have gaps after a stride or dropped ticks); timestamps must
// increase strictly. Every file is written atomically. frames.txt and
// groundtruth.txt are rewritten every `flush_every` frames and by Finish(),
// so an interrupted run leaves a readable prefix of the sequence.
//
//   RIR_ASSIGN_OR_RETURN(auto writer, RigSequenceWriter::Create(dir, rig));
//   for (...) RIR_RETURN_IF_ERROR(writer->Write(frame));
//   RIR_RETURN_IF_ERROR(writer->Finish());

#include <memory>
#include <optional>
#include <string>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct RigSequenceWriterOptions {
  // Refuse to write into a folder that already holds a rig.yaml.
  bool overwrite = false;
  // Write ground-truth label maps when frames carry them.
  bool write_labels = true;
  // Rewrite frames.txt / groundtruth.txt every this many frames (>= 1).
  int flush_every = 100;
};

class RigSequenceWriter {
 public:
  // Creates the folder (and parents) and writes rig.yaml (and
  // rig_groundtruth.yaml when `true_rig` is given).
  static StatusOr<std::unique_ptr<RigSequenceWriter>> Create(
      const std::string& path, const Rig& rig,
      const std::optional<Rig>& true_rig = std::nullopt,
      const RigSequenceWriterOptions& options = {});

  // Writes instances.yaml (any time before Finish).
  Status WriteInstances(const InstanceTable& table);

  // Writes one frame: one image per rig camera, sizes as in the rig.
  Status Write(const RigFrame& frame);

  // Writes frames.txt and groundtruth.txt. Idempotent.
  Status Finish();

  int64_t frames_written() const {
    return static_cast<int64_t>(stamps_.size());
  }
  const std::string& path() const { return path_; }

 private:
  RigSequenceWriter() = default;
  Status WriteIndexFiles();
  // Writes one image of `frame`: kind 0 colour, 1 depth, 2 labels.
  Status WriteJob(const RigFrame& frame, const std::string& stem, int kind,
                  size_t camera) const;

  std::string path_;
  Rig rig_;
  RigSequenceWriterOptions options_;
  std::vector<double> stamps_;
  Trajectory groundtruth_;
};

// "000042" for tick 42.
std::string TickFileStem(int64_t tick);

// The index files of a rig sequence, as RigSequenceWriter writes them (also
// for writers of image-less truth folders): frames.txt with ticks 0, 1, ...
// and the given stamps, and groundtruth.txt (TUM) with its standard
// comment. Both atomically; the trajectory's stamps must increase strictly.
Status WriteFramesTxt(const std::vector<double>& stamps_s,
                      const std::string& path);
Status WriteGroundTruthTxt(const Trajectory& world_from_base,
                           const std::string& path);

}  // namespace rir
