// sources/WriteRigSequence — writes any stream of rig frames as a rig
// sequence (design §5), e.g. a TUM or 7-Scenes sequence as a one-camera rig.
//
// Inputs:  FRAMES (stream, rir.RigFrame), RIG (side, rir.Rig),
//          TRUE_RIG (side, rir.Rig, optional) -> rig_groundtruth.yaml,
//          INSTANCES (side, rir.InstanceTable, optional) -> instances.yaml.
// Outputs: none (files; every file written atomically, and the folder
//          appears only when the stream ended and the run succeeded).
// Params:  path (path, required) output folder; overwrite (bool, false)
//          allow writing over an existing rig sequence; write_labels (bool,
//          true) write GT label maps when frames carry them.
//
// Example:
//   - name: save
//     type: sources/WriteRigSequence
//     inputs: {FRAMES: rig_frames, RIG: rig}
//     params: {path: out/kitchen}

#include "engine/vision/io/rig_sequence_writer.h"
#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class WriteRigSequence : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("sources/WriteRigSequence",
                   "Writes a stream of rig frames as a rig sequence folder.");
    c.Input(StreamPort<RigFrame>("FRAMES", "frames to write"));
    c.Input(SidePort<Rig>("RIG", "the rig the frames were taken with"));
    c.Input(SidePort<Rig>("TRUE_RIG", "ground-truth rig").Optional());
    c.Input(SidePort<InstanceTable>("INSTANCES", "instance table").Optional());
    c.params.Path("path", "", "output folder").Required().OutputFolder();
    c.params.Bool("overwrite", false,
                  "allow writing into a folder that holds a rig sequence");
    c.params.Bool("write_labels", true,
                  "write ground-truth label maps when frames carry them");
    return c;
  }

  Status Open(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input<Rig>("RIG"));
    std::optional<Rig> true_rig;
    if (!ctx.InputPacket("TRUE_RIG").IsEmpty()) {
      RIR_ASSIGN_OR_RETURN(const Rig* t, ctx.Input<Rig>("TRUE_RIG"));
      true_rig = *t;
    }
    RigSequenceWriterOptions options;
    options.overwrite = ctx.params().GetBool("overwrite");
    options.write_labels = ctx.params().GetBool("write_labels");
    StatusOr<std::unique_ptr<RigSequenceWriter>> writer =
        RigSequenceWriter::Create(ctx.params().GetString("path"), *rig,
                                  true_rig, options);
    if (!writer.ok()) return writer.status().WithContext("param path");
    writer_ = std::move(writer).value();
    if (!ctx.InputPacket("INSTANCES").IsEmpty()) {
      RIR_ASSIGN_OR_RETURN(const InstanceTable* table,
                           ctx.Input<InstanceTable>("INSTANCES"));
      RIR_RETURN_IF_ERROR(writer_->WriteInstances(*table));
    }
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const RigFrame* frame, ctx.Input<RigFrame>("FRAMES"));
    RIR_RETURN_IF_ERROR(writer_->Write(*frame));
    ctx.AddCounter("frames_written", 1);
    return Status::Ok();
  }

  Status Close(NodeContext& ctx) override {
    if (!writer_) return Status::Ok();
    // A failed run leaves no sequence that looks whole: the partial folder
    // goes with the writer, and `path` stays as it was.
    if (ctx.run_failed()) {
      writer_.reset();
      return Status::Ok();
    }
    return writer_->Finish().WithContext("param path");
  }

 private:
  std::unique_ptr<RigSequenceWriter> writer_;
};

}  // namespace

Status RegisterWriteRigSequence(NodeRegistry& registry) {
  return registry.Register<WriteRigSequence>();
}

}  // namespace rir::sources
