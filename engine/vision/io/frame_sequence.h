#pragma once
// FrameSequence: a random-access, re-readable sequence of rig frames, the
// side value (payload rir.FrameSequence) a dataset source offers on its
// SEQUENCE port besides its FRAMES stream. A node that needs a second pass
// over the frames (view selection after SfM, association, propagation, the
// label metric) reads the sequence; nothing else opens a dataset folder
// again. The source applies the frame selection (first, last, stride) and
// the camera choice once, so the frames of the sequence are exactly the
// frames of the stream: frame i has tick tick(i) on the stream.
//
//   RIR_ASSIGN_OR_RETURN(const FrameSequence* seq,
//                        ctx.Input<FrameSequence>("SEQUENCE"));
//   for (int64_t i = 0; i < seq->size(); ++i) {
//     RIR_ASSIGN_OR_RETURN(std::shared_ptr<const RigFrame> frame,
//                          seq->Read(i));
//   }
//
// Memory: a dataset-backed sequence (OpenDatasetSequence) holds the
// per-frame timestamps and ground-truth poses, never images: Read decodes
// the frame from disk on each call and keeps nothing, so a consumer holding
// one frame at a time stays bounded whatever the number of frames.
// InMemoryFrameSequence holds its frames (tests, scenes built in memory).
//
// Thread safety: every method is const and may be called from several
// threads at once (the dataset reader keeps no state between reads).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/packet.h"
#include "engine/runtime/status.h"
#include "engine/runtime/type_registry.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/types.h"

namespace rir {

class FrameSequence {
 public:
  virtual ~FrameSequence() = default;

  // Number of frames; frame indices are 0 .. size() - 1.
  virtual int64_t size() const = 0;
  // The rig of the frames (after the source's camera selection): frame
  // images are in the order of its cameras.
  virtual const Rig& rig() const = 0;
  // The ground-truth rig when the source has one (simulator), else rig().
  virtual const Rig& true_rig() const = 0;
  // Tick of frame i on the source's stream (ascending in i).
  virtual int64_t tick(int64_t i) const = 0;
  virtual double timestamp_s(int64_t i) const = 0;
  // Ground-truth world_from_camera of camera `camera` of frame i without
  // reading images; nullopt when the frame has no ground-truth pose.
  virtual std::optional<Rigid3d> world_from_camera(int64_t i,
                                                   int camera) const = 0;
  // Frame i with its images and ground truth (labels included when the
  // source has them). Fails naming the frame and the file.
  virtual StatusOr<std::shared_ptr<const RigFrame>> Read(int64_t i) const = 0;
  // The dataset folder; "" for a sequence built in memory.
  virtual std::string path() const = 0;
  // The source's index of frame i (dataset frame number before the
  // selection), for messages.
  virtual int64_t source_index(int64_t i) const = 0;
  // For messages: "/data/seq (stride 2, 135 frames)" or "frames in memory
  // (8 frames)".
  virtual std::string Describe() const = 0;

  // Frame index of `tick`, or -1 when no frame has it.
  int64_t IndexOfTick(int64_t tick) const;
};

// The sequence of `reader` (already opened with its selection; `options`
// as it was opened with, for Describe). Shares the reader.
std::shared_ptr<const FrameSequence> MakeDatasetSequence(
    std::shared_ptr<const DatasetReader> reader, const DatasetOptions& options);

// Frames held in memory, in tick order (ticks strictly ascending). Ground
// truth poses come from each frame (WorldFromCamera with `true_rig`).
class InMemoryFrameSequence : public FrameSequence {
 public:
  // Fails when ticks are not strictly ascending or a frame's image count is
  // not the rig's camera count.
  static StatusOr<std::shared_ptr<const InMemoryFrameSequence>> Create(
      Rig rig, std::vector<std::shared_ptr<const RigFrame>> frames,
      std::optional<Rig> true_rig = std::nullopt);

  int64_t size() const override { return static_cast<int64_t>(frames_.size()); }
  const Rig& rig() const override { return rig_; }
  const Rig& true_rig() const override { return true_rig_ ? *true_rig_ : rig_; }
  int64_t tick(int64_t i) const override { return frames_.at(i)->tick; }
  double timestamp_s(int64_t i) const override {
    return frames_.at(i)->timestamp_s;
  }
  std::optional<Rigid3d> world_from_camera(int64_t i,
                                           int camera) const override;
  StatusOr<std::shared_ptr<const RigFrame>> Read(int64_t i) const override;
  std::string path() const override { return ""; }
  int64_t source_index(int64_t i) const override { return i; }
  std::string Describe() const override;

 private:
  Rig rig_;
  std::optional<Rig> true_rig_;
  std::vector<std::shared_ptr<const RigFrame>> frames_;
};

// A rir.FrameSequence packet of `frames` held in memory (tests, scenes
// built in memory); fails as InMemoryFrameSequence::Create does.
StatusOr<Packet> InMemorySequencePacket(
    Rig rig, std::vector<RigFrame> frames,
    std::optional<Rig> true_rig = std::nullopt);

// Registers rir.FrameSequence (and rir.Artifacts, artifacts.h).
Status RegisterSequenceTypes(TypeRegistry& registry);

}  // namespace rir

RIR_DECLARE_TYPE_KEY(rir::FrameSequence, "rir.FrameSequence");
