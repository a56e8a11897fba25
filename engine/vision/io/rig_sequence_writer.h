#pragma once
// Writes the rig sequence format of design §5:
//
//   SEQ/rig.yaml, [rig_groundtruth.yaml], frames.txt,
//   <camera>/color/NNNNNN.png, <camera>/depth/NNNNNN.png,
//   [groundtruth.txt], [labels/<camera>/NNNNNN.png], [instances.yaml]
//
// Frames get ticks 0, 1, 2, ... in the order they are written (the input's
// own ticks may have gaps after a stride or dropped ticks); timestamps must
// increase strictly. Every file is written atomically.
//
// The folder appears complete or not at all. The writer fills a sibling
// folder SEQ.partial-XXXXXX, marked unfinished by a file `.unfinished` that
// the rig sequence reader refuses, and Finish() renames it to SEQ. A writer
// destroyed before Finish() (a failed frame, an exception, a failed run)
// removes that folder, and SEQ is left as it was. SEQ must be absent, an
// empty folder, or — with `overwrite` — a rig sequence (it holds rig.yaml),
// which Finish() replaces as a whole once the new one is complete.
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
  // Replace a folder that already holds a rig sequence (rig.yaml); without
  // it such a folder is refused.
  bool overwrite = false;
  // Write ground-truth label maps when frames carry them.
  bool write_labels = true;
};

// The file that marks a rig sequence folder as still being written.
inline constexpr char kUnfinishedMarker[] = ".unfinished";

class RigSequenceWriter {
 public:
  // Checks `path` (see above), creates its parents and the folder being
  // written, and writes rig.yaml (and rig_groundtruth.yaml when `true_rig`
  // is given) into it.
  static StatusOr<std::unique_ptr<RigSequenceWriter>> Create(
      const std::string& path, const Rig& rig,
      const std::optional<Rig>& true_rig = std::nullopt,
      const RigSequenceWriterOptions& options = {});

  // Writes instances.yaml (any time before Finish).
  Status WriteInstances(const InstanceTable& table);

  // Writes one frame: one image per rig camera, sizes as in the rig.
  Status Write(const RigFrame& frame);

  // Writes frames.txt and groundtruth.txt and moves the folder into place.
  // Idempotent once it succeeded. When the move fails, the complete folder
  // stays where it was written (named in the error) for the caller to keep.
  Status Finish();

  // Removes the folder being written unless Finish() moved it into place.
  ~RigSequenceWriter();
  RigSequenceWriter(const RigSequenceWriter&) = delete;
  RigSequenceWriter& operator=(const RigSequenceWriter&) = delete;

  int64_t frames_written() const {
    return static_cast<int64_t>(stamps_.size());
  }
  // The sequence folder (as given to Create).
  const std::string& path() const { return path_; }
  // Where files go until Finish(): the partial folder, then path(). Files a
  // caller adds to the sequence folder (a mesh, a top view) go here.
  const std::string& write_path() const { return write_path_; }

 private:
  RigSequenceWriter() = default;
  Status WriteIndexFiles();
  // Renames write_path_ to path_ (replacing an old sequence there).
  Status MoveIntoPlace();
  // Writes one image of `frame`: kind 0 colour, 1 depth, 2 labels.
  Status WriteJob(const RigFrame& frame, const std::string& stem, int kind,
                  size_t camera) const;

  std::string path_;
  std::string write_path_;
  bool finished_ = false;
  bool keep_partial_ = false;  // Finish wrote it all but could not move it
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
