#pragma once
// The shared body of the dataset source nodes (sources/RigSequence,
// TumRgbd, FrameFolder, Apc, Icl, and Auto, which detects the format): each
// opens a DatasetReader of one format and emits its frames as a stream of
// rir.RigFrame, ground truth attached.
//
// Outputs: FRAMES      (stream, rir.RigFrame) one per selected frame,
//                      tick = index in the selection, dataset timestamps
//          SEQUENCE    (side, rir.FrameSequence) the same selected frames,
//                      re-readable by index, ground-truth labels always
//                      decoded (engine/vision/io/frame_sequence.h): the
//                      second pass of the annotation and evaluation nodes
//          RIG         (side, rir.Rig) the rig after camera selection
//          INSTANCES   (side, rir.InstanceTable) when the dataset has one
//          GROUNDTRUTH (side, rir.Trajectory) world_from_base of the
//                      selected frames that have a ground-truth pose
// Params:  path (path, required), first, last, stride (frames), cameras,
//          labels (false: skip decoding label maps on FRAMES).
// A graph that names no stream for FRAMES gets only the side values: the
// source then reads no frame itself (the sequence's consumers do).

#include <memory>
#include <string>

#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/ports.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"

namespace rir::sources {

// The params first, last, stride, cameras and labels, bound to
// DatasetOptions (its defaults are theirs).
const ParamBinding<DatasetOptions>& DatasetParams();

class DatasetSource : public Node {
 public:
  static constexpr StreamOut<RigFrame> kFrames{
      "FRAMES", "one rig frame per selected frame"};
  static constexpr SideOut<FrameSequence> kSequence{
      "SEQUENCE",
      "the selected frames, re-readable by index (for nodes that need a "
      "second pass), with ground-truth labels"};
  static constexpr SideOut<Rig> kRig{"RIG", "the rig (after camera selection)"};
  static constexpr SideOut<Rig> kTrueRig{
      "TRUE_RIG",
      "the rig that took the images: a simulator sequence's "
      "rig_groundtruth.yaml, else RIG (training on ground-truth poses "
      "needs it)"};
  static constexpr SideOut<InstanceTable> kInstances{
      "INSTANCES", "instance table, when the dataset has one", kOptionalPort};
  static constexpr SideOut<Trajectory> kGroundTruth{
      "GROUNDTRUTH", "ground-truth world_from_base of the selected frames",
      kOptionalPort};

  // The contract every dataset source shares; `type` and `doc` name it.
  static NodeContract MakeContract(const std::string& type,
                                   const std::string& doc);

  explicit DatasetSource(std::string format) : format_(std::move(format)) {}
  Status Open(NodeContext& ctx) override;
  Status Process(NodeContext& ctx) override;

 private:
  std::string format_;
  std::shared_ptr<const DatasetReader> reader_;
  bool stream_ = true;  // FRAMES is connected
};

// Registration functions, one per node file.
Status RegisterRigSequence(NodeRegistry& registry);
Status RegisterTumRgbd(NodeRegistry& registry);
Status RegisterFrameFolder(NodeRegistry& registry);
Status RegisterApc(NodeRegistry& registry);
Status RegisterIcl(NodeRegistry& registry);
Status RegisterAuto(NodeRegistry& registry);
Status RegisterCollectSequence(NodeRegistry& registry);
Status RegisterWriteRigSequence(NodeRegistry& registry);
Status RegisterWriteTrajectory(NodeRegistry& registry);
Status RegisterWritePointCloud(NodeRegistry& registry);

}  // namespace rir::sources
