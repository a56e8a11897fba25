// sources/WriteRigSequence — writes any stream of rig frames as a rig
// sequence (design §5), e.g. a TUM or 7-Scenes sequence as a one-camera rig.
//
// Inputs:  FRAMES (stream, rir.RigFrame), RIG (side, rir.Rig),
//          TRUE_RIG (side, rir.Rig, optional) -> rig_groundtruth.yaml,
//          INSTANCES (side, rir.InstanceTable, optional) -> instances.yaml.
// Outputs: none (files; every file written atomically, and the folder
//          appears only when the stream ended and the run succeeded).
// Params:  path (path, required) output folder; overwrite (bool) allow
//          writing over an existing rig sequence; write_labels (bool) write
//          GT label maps when frames carry them. Defaults:
//          RigSequenceWriterOptions and the README's table.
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

const ParamBinding<RigSequenceWriterOptions>& WriterParams() {
  static const ParamBinding<RigSequenceWriterOptions> b = [] {
    using O = RigSequenceWriterOptions;
    ParamBinding<O> p;
    p.Bind("overwrite", &O::overwrite,
           "allow writing into a folder that holds a rig sequence");
    p.Bind("write_labels", &O::write_labels,
           "write ground-truth label maps when frames carry them");
    return p;
  }();
  return b;
}

class WriteRigSequence : public Node {
 public:
  static constexpr StreamIn<RigFrame> kFrames{"FRAMES", "frames to write"};
  static constexpr SideIn<Rig> kRig{"RIG",
                                    "the rig the frames were taken with"};
  static constexpr SideIn<Rig> kTrueRig{"TRUE_RIG", "ground-truth rig",
                                        kOptionalPort};
  static constexpr SideIn<InstanceTable> kInstances{
      "INSTANCES", "instance table", kOptionalPort};

  static NodeContract Contract() {
    NodeContract c("sources/WriteRigSequence",
                   "Writes a stream of rig frames as a rig sequence folder.");
    c.Input(kFrames).Input(kRig).Input(kTrueRig).Input(kInstances);
    c.params.Path("path", "", "output folder").Required().OutputFolder();
    WriterParams().AddTo(&c.params);
    return c;
  }

  Status Open(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    std::optional<Rig> true_rig;
    RIR_ASSIGN_OR_RETURN(const Rig* truth, ctx.Input(kTrueRig));
    if (truth != nullptr) true_rig = *truth;
    const RigSequenceWriterOptions options =
        WriterParams().Apply(ctx.params());
    StatusOr<std::unique_ptr<RigSequenceWriter>> writer =
        RigSequenceWriter::Create(ctx.params().GetString("path"), *rig,
                                  true_rig, options);
    if (!writer.ok()) return writer.status().WithContext("param path");
    writer_ = std::move(writer).value();
    RIR_ASSIGN_OR_RETURN(const InstanceTable* table, ctx.Input(kInstances));
    if (table != nullptr) {
      RIR_RETURN_IF_ERROR(writer_->WriteInstances(*table));
    }
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const RigFrame* frame, ctx.Input(kFrames));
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
