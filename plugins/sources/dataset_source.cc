#include "plugins/sources/dataset_source.h"

#include "engine/vision/io/frame_sequence.h"

namespace rir::sources {

const ParamBinding<DatasetOptions>& DatasetParams() {
  static const ParamBinding<DatasetOptions> b = [] {
    using O = DatasetOptions;
    ParamBinding<O> p;
    p.Bind("first", &O::first, "first frame of the dataset to read")
        .Min(0)
        .Units("frames");
    p.Bind("last", &O::last, "last frame to read, inclusive (-1 = the end)")
        .Min(-1)
        .Units("frames");
    p.Bind("stride", &O::stride, "read every stride-th frame")
        .Min(1)
        .Units("frames");
    p.Bind("cameras", &O::cameras,
           "camera names to keep, in this order (empty = all)");
    p.Bind("labels", &O::labels,
           "decode ground-truth label maps on FRAMES (false: the stream "
           "carries none, for stages that never use them, e.g. SfM; "
           "SEQUENCE always has them)");
    return p;
  }();
  return b;
}

NodeContract DatasetSource::MakeContract(const std::string& type,
                                         const std::string& doc) {
  NodeContract c(type, doc);
  c.Output(kFrames)
      .Output(kSequence)
      .Output(kRig)
      .Output(kTrueRig)
      .Output(kInstances)
      .Output(kGroundTruth);
  c.params.Path("path", "", "dataset folder").Required();
  DatasetParams().AddTo(&c.params);
  return c;
}

Status DatasetSource::Open(NodeContext& ctx) {
  const DatasetOptions options = DatasetParams().Apply(ctx.params());
  // Without a FRAMES stream in the graph the source only offers SEQUENCE
  // (and its side values): no frame is read here.
  stream_ = ctx.IsOutputConnected(kFrames.name());
  DatasetOptions sequence_options = options;
  sequence_options.labels = true;
  auto open = [&](const DatasetOptions& o)
      -> StatusOr<std::shared_ptr<const DatasetReader>> {
    StatusOr<std::unique_ptr<DatasetReader>> reader =
        OpenDataset(ctx.params().GetString("path"), o, format_);
    if (!reader.ok()) return reader.status().WithContext("param path");
    return std::shared_ptr<const DatasetReader>(std::move(reader).value());
  };
  RIR_ASSIGN_OR_RETURN(reader_, open(stream_ ? options : sequence_options));
  if (ctx.IsOutputConnected(kSequence.name())) {
    std::shared_ptr<const DatasetReader> sequence_reader = reader_;
    if (stream_ && !options.labels) {
      // The stream skips label decoding; the second pass needs the labels.
      RIR_ASSIGN_OR_RETURN(sequence_reader, open(sequence_options));
    }
    RIR_RETURN_IF_ERROR(ctx.EmitPacket(
        kSequence, Packet::FromShared<FrameSequence>(MakeDatasetSequence(
                       std::move(sequence_reader), sequence_options))));
  }
  ctx.SetExpectedTicks(stream_ ? reader_->num_frames() : 0);
  RIR_RETURN_IF_ERROR(ctx.EmitPacket(kRig, Packet::Make<Rig>(reader_->rig())));
  RIR_RETURN_IF_ERROR(
      ctx.EmitPacket(kTrueRig, Packet::Make<Rig>(reader_->true_rig())));
  if (reader_->instances()) {
    RIR_RETURN_IF_ERROR(ctx.EmitPacket(
        kInstances, Packet::Make<InstanceTable>(*reader_->instances())));
  }
  if (reader_->ground_truth().poses) {
    Trajectory gt;
    for (int64_t i = 0; i < reader_->num_frames(); ++i) {
      if (std::optional<Rigid3d> pose = reader_->world_from_base(i)) {
        gt.entries.push_back({reader_->timestamp_s(i), *pose});
      }
    }
    RIR_RETURN_IF_ERROR(
        ctx.EmitPacket(kGroundTruth, Packet::Make<Trajectory>(std::move(gt))));
  }
  return Status::Ok();
}

Status DatasetSource::Process(NodeContext& ctx) {
  const int64_t tick = ctx.tick();
  if (!stream_ || tick >= reader_->num_frames()) return Status::Stop();
  RIR_ASSIGN_OR_RETURN(RigFrame frame, reader_->ReadFrame(tick));
  const double stamp = frame.timestamp_s;
  return ctx.EmitAt(kFrames, std::move(frame), tick, stamp);
}

}  // namespace rir::sources
