#include "plugins/sources/dataset_source.h"

#include "engine/vision/io/frame_sequence.h"

namespace rir::sources {

NodeContract DatasetSource::MakeContract(const std::string& type,
                                         const std::string& doc) {
  NodeContract c(type, doc);
  c.Output(StreamPort<RigFrame>("FRAMES", "one rig frame per selected frame"));
  c.Output(SidePort<FrameSequence>(
      "SEQUENCE",
      "the selected frames, re-readable by index (for nodes that need a "
      "second pass), with ground-truth labels"));
  c.Output(SidePort<Rig>("RIG", "the rig (after camera selection)"));
  c.Output(SidePort<InstanceTable>("INSTANCES",
                                   "instance table, when the dataset has one")
               .Optional());
  c.Output(
      SidePort<Trajectory>(
          "GROUNDTRUTH", "ground-truth world_from_base of the selected frames")
          .Optional());
  c.params.Path("path", "", "dataset folder").Required();
  c.params.Int("first", 0, "first frame of the dataset to read")
      .Min(0)
      .Units("frames");
  c.params.Int("last", -1, "last frame to read, inclusive (-1 = the end)")
      .Min(-1)
      .Units("frames");
  c.params.Int("stride", 1, "read every stride-th frame")
      .Min(1)
      .Units("frames");
  c.params.StringList("cameras", {},
                      "camera names to keep, in this order (empty = all)");
  c.params.Bool("labels", true,
                "decode ground-truth label maps on FRAMES (false: the "
                "stream carries none, for stages that never use them, e.g. "
                "SfM; SEQUENCE always has them)");
  return c;
}

Status DatasetSource::Open(NodeContext& ctx) {
  DatasetOptions options;
  options.first = ctx.params().GetInt("first");
  options.last = ctx.params().GetInt("last");
  options.stride = ctx.params().GetInt("stride");
  options.cameras = ctx.params().GetStrings("cameras");
  options.labels = ctx.params().GetBool("labels");
  // Without a FRAMES stream in the graph the source only offers SEQUENCE
  // (and its side values): no frame is read here.
  stream_ = ctx.IsOutputConnected("FRAMES");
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
  if (ctx.IsOutputConnected("SEQUENCE")) {
    std::shared_ptr<const DatasetReader> sequence_reader = reader_;
    if (stream_ && !options.labels) {
      // The stream skips label decoding; the second pass needs the labels.
      RIR_ASSIGN_OR_RETURN(sequence_reader, open(sequence_options));
    }
    RIR_RETURN_IF_ERROR(ctx.EmitPacket(
        "SEQUENCE", Packet::FromShared<FrameSequence>(MakeDatasetSequence(
                        std::move(sequence_reader), sequence_options))));
  }
  ctx.SetExpectedTicks(stream_ ? reader_->num_frames() : 0);
  RIR_RETURN_IF_ERROR(ctx.EmitPacket("RIG", Packet::Make<Rig>(reader_->rig())));
  if (reader_->instances()) {
    RIR_RETURN_IF_ERROR(ctx.EmitPacket(
        "INSTANCES", Packet::Make<InstanceTable>(*reader_->instances())));
  }
  if (reader_->ground_truth().poses) {
    Trajectory gt;
    for (int64_t i = 0; i < reader_->num_frames(); ++i) {
      if (std::optional<Rigid3d> pose = reader_->world_from_base(i)) {
        gt.entries.push_back({reader_->timestamp_s(i), *pose});
      }
    }
    RIR_RETURN_IF_ERROR(
        ctx.EmitPacket("GROUNDTRUTH", Packet::Make<Trajectory>(std::move(gt))));
  }
  return Status::Ok();
}

Status DatasetSource::Process(NodeContext& ctx) {
  const int64_t tick = ctx.tick();
  if (!stream_ || tick >= reader_->num_frames()) return Status::Stop();
  RIR_ASSIGN_OR_RETURN(RigFrame frame, reader_->ReadFrame(tick));
  const double stamp = frame.timestamp_s;
  return ctx.EmitAt<RigFrame>("FRAMES", std::move(frame), tick, stamp);
}

}  // namespace rir::sources
