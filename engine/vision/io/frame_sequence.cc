#include "engine/vision/io/frame_sequence.h"

#include <algorithm>

#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/vision_types_codec.h"

namespace rir {
namespace {

class DatasetSequence : public FrameSequence {
 public:
  DatasetSequence(std::shared_ptr<const DatasetReader> reader,
                  const DatasetOptions& options)
      : reader_(std::move(reader)), options_(options) {}

  int64_t size() const override { return reader_->num_frames(); }
  const Rig& rig() const override { return reader_->rig(); }
  const Rig& true_rig() const override { return reader_->true_rig(); }
  int64_t tick(int64_t i) const override { return i; }
  double timestamp_s(int64_t i) const override {
    return reader_->timestamp_s(i);
  }
  std::optional<Rigid3d> world_from_camera(int64_t i,
                                           int camera) const override {
    std::optional<Rigid3d> world_from_base = reader_->world_from_base(i);
    if (!world_from_base) return std::nullopt;
    return *world_from_base *
           reader_->true_rig().cameras.at(camera).base_from_camera;
  }
  StatusOr<std::shared_ptr<const RigFrame>> Read(int64_t i) const override {
    StatusOr<RigFrame> frame = reader_->ReadFrame(i);
    if (!frame.ok()) return frame.status().WithContext(reader_->path());
    return std::make_shared<const RigFrame>(std::move(frame).value());
  }
  std::string path() const override { return reader_->path(); }
  int64_t source_index(int64_t i) const override {
    return reader_->dataset_index(i);
  }
  std::string Describe() const override {
    return reader_->path() + " (stride " + std::to_string(options_.stride) +
           ", " + std::to_string(size()) + " frames)";
  }

 private:
  std::shared_ptr<const DatasetReader> reader_;
  DatasetOptions options_;
};

}  // namespace

int64_t FrameSequence::IndexOfTick(int64_t t) const {
  // Ticks ascend with the index: binary search.
  int64_t lo = 0, hi = size();
  while (lo < hi) {
    const int64_t mid = lo + (hi - lo) / 2;
    if (tick(mid) < t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo < size() && tick(lo) == t ? lo : -1;
}

std::shared_ptr<const FrameSequence> MakeDatasetSequence(
    std::shared_ptr<const DatasetReader> reader,
    const DatasetOptions& options) {
  return std::make_shared<const DatasetSequence>(std::move(reader), options);
}

StatusOr<std::shared_ptr<const InMemoryFrameSequence>>
InMemoryFrameSequence::Create(
    Rig rig, std::vector<std::shared_ptr<const RigFrame>> frames,
    std::optional<Rig> true_rig) {
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i] == nullptr) {
      return InvalidArgumentError("frame " + std::to_string(i) + " is null");
    }
    if (i > 0 && frames[i]->tick <= frames[i - 1]->tick) {
      return InvalidArgumentError(
          "frame ticks must ascend: tick " + std::to_string(frames[i]->tick) +
          " after tick " + std::to_string(frames[i - 1]->tick));
    }
    if (frames[i]->images.size() != rig.cameras.size()) {
      return InvalidArgumentError(
          "tick " + std::to_string(frames[i]->tick) + ": " +
          std::to_string(frames[i]->images.size()) + " images for a rig of " +
          std::to_string(rig.cameras.size()) + " cameras");
    }
  }
  auto seq = std::shared_ptr<InMemoryFrameSequence>(new InMemoryFrameSequence);
  seq->rig_ = std::move(rig);
  seq->true_rig_ = std::move(true_rig);
  seq->frames_ = std::move(frames);
  return std::shared_ptr<const InMemoryFrameSequence>(std::move(seq));
}

std::optional<Rigid3d> InMemoryFrameSequence::world_from_camera(
    int64_t i, int camera) const {
  return WorldFromCamera(*frames_.at(i), true_rig(), camera);
}

StatusOr<std::shared_ptr<const RigFrame>> InMemoryFrameSequence::Read(
    int64_t i) const {
  if (i < 0 || i >= size()) {
    return OutOfRangeError("frame " + std::to_string(i) + " of " +
                           std::to_string(size()));
  }
  return frames_[i];
}

std::string InMemoryFrameSequence::Describe() const {
  return "frames in memory (" + std::to_string(size()) + " frames)";
}

StatusOr<Packet> InMemorySequencePacket(Rig rig, std::vector<RigFrame> frames,
                                        std::optional<Rig> true_rig) {
  std::vector<std::shared_ptr<const RigFrame>> shared;
  shared.reserve(frames.size());
  for (RigFrame& f : frames) {
    shared.push_back(std::make_shared<const RigFrame>(std::move(f)));
  }
  RIR_ASSIGN_OR_RETURN(
      std::shared_ptr<const InMemoryFrameSequence> sequence,
      InMemoryFrameSequence::Create(std::move(rig), std::move(shared),
                                    std::move(true_rig)));
  return Packet::FromShared<FrameSequence>(std::move(sequence));
}

Status RegisterSequenceTypes(TypeRegistry& registry) {
  TypeInfo sequence;
  sequence.key = TypeKey<FrameSequence>();
  sequence.human_name = "re-readable sequence of rig frames (random access)";
  RIR_RETURN_IF_ERROR(registry.Register(sequence));
  TypeInfo artifacts;
  artifacts.key = TypeKey<ArtifactList>();
  artifacts.human_name = "records of files a writer wrote (path, kind, count)";
  SetVisionTypeCodec(&artifacts);
  return registry.Register(artifacts);
}

}  // namespace rir
