// sources/WritePointCloud — fuses the frames of a stream into one coloured,
// voxel-downsampled point cloud and writes it as .ply (MeshLab,
// CloudCompare, Open3D).
//
// Inputs:  FRAMES (stream, rir.RigFrame), RIG (side, rir.Rig),
//          INSTANCES (side, rir.InstanceTable, optional; display colours),
//          TRAJECTORY (side, rir.Trajectory, optional): world_from_base by
//          timestamp; without it each frame's ground-truth pose is used.
// Outputs: none (the file, written in Close, atomically).
// Params:  path (path, required) output .ply; color_by (rgb|instance);
//          voxel_m (double, m, > 0); pixel_stride (int, px, >= 1);
//          ascii (bool) ASCII instead of binary PLY. Defaults: the
//          contract below (`rir describe`) and the README's table.
// Frames without a pose are skipped (counted as frames_without_pose).
// The cloud is re-downsampled whenever it grows past 4 M points, so memory
// stays bounded by the scene's voxel count.
//
// Example:
//   - name: cloud
//     type: sources/WritePointCloud
//     inputs: {FRAMES: rig_frames, RIG: rig}
//     params: {path: out/cloud.ply, voxel_m: 0.02}

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/ply_writer.h"
#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

constexpr size_t kCompactAtPoints = 4'000'000;

class WritePointCloud : public Node {
 public:
  static constexpr StreamIn<RigFrame> kFrames{"FRAMES", "frames to fuse"};
  static constexpr SideIn<Rig> kRig{"RIG", "the rig of the frames"};
  static constexpr SideIn<InstanceTable> kInstances{
      "INSTANCES", "display colours", kOptionalPort};
  static constexpr SideIn<Trajectory> kTrajectory{
      "TRAJECTORY", "world_from_base by timestamp (else GT)", kOptionalPort};

  static NodeContract Contract() {
    NodeContract c("sources/WritePointCloud",
                   "Writes a coloured, voxel-downsampled .ply of the frames.");
    c.Input(kFrames).Input(kRig).Input(kInstances).Input(kTrajectory);
    c.params.Path("path", "", "output .ply file").Required().OutputFile();
    c.params.Enum("color_by", "rgb", {"rgb", "instance"},
                  "point colour: image colour or instance colour");
    c.params.Double("voxel_m", 0.01, "voxel size of the downsampling")
        .Range(1e-4, 10.0)
        .Units("m");
    c.params.Int("pixel_stride", 2, "use every n-th pixel in both directions")
        .Range(1, 64)
        .Units("px");
    c.params.Bool("ascii", false, "write ASCII PLY instead of binary");
    return c;
  }

  Status Open(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    rig_ = *rig;
    RIR_ASSIGN_OR_RETURN(const InstanceTable* instances,
                         ctx.Input(kInstances));
    if (instances != nullptr) instances_ = *instances;
    RIR_ASSIGN_OR_RETURN(const Trajectory* trajectory, ctx.Input(kTrajectory));
    if (trajectory != nullptr) trajectory_ = *trajectory;
    by_instance_ = ctx.params().GetString("color_by") == "instance";
    voxel_m_ = ctx.params().GetDouble("voxel_m");
    stride_ = static_cast<int>(ctx.params().GetInt("pixel_stride"));
    path_ = ctx.params().GetString("path");
    ascii_ = ctx.params().GetBool("ascii");
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const RigFrame* frame, ctx.Input(kFrames));
    std::optional<Rigid3d> world_from_base = frame->world_from_base;
    if (trajectory_) {
      world_from_base = trajectory_->Interpolate(frame->timestamp_s, 0.05);
    }
    for (size_t c = 0; c < frame->images.size() && c < rig_.cameras.size();
         ++c) {
      RigFrame posed = *frame;
      posed.world_from_base = world_from_base;
      if (trajectory_) posed.world_from_camera.clear();
      const std::optional<Rigid3d> pose =
          WorldFromCamera(posed, rig_, static_cast<int>(c));
      if (!pose) {
        ctx.AddCounter("frames_without_pose", 1);
        continue;
      }
      const LabelMap* labels = c < frame->labels.size() && frame->labels[c]
                                   ? &*frame->labels[c]
                                   : nullptr;
      if (by_instance_ && labels == nullptr) {
        return FailedPreconditionError(
            "color_by = instance but frame " + std::to_string(frame->tick) +
            " camera " + rig_.cameras[c].name + " has no label map");
      }
      RIR_RETURN_IF_ERROR(AppendRgbdToCloud(
          rig_.cameras[c], *pose, frame->images[c], labels,
          instances_ ? &*instances_ : nullptr,
          by_instance_ ? CloudColoring::kInstance : CloudColoring::kRgb,
          stride_, &cloud_));
    }
    if (cloud_.points.size() > kCompactAtPoints) {
      RIR_ASSIGN_OR_RETURN(cloud_, VoxelDownsample(cloud_, voxel_m_));
    }
    return Status::Ok();
  }

  Status Close(NodeContext& ctx) override {
    if (path_.empty()) return Status::Ok();  // Open failed
    RIR_ASSIGN_OR_RETURN(ColoredCloud thin, VoxelDownsample(cloud_, voxel_m_));
    ctx.AddCounter("points_written", static_cast<double>(thin.points.size()));
    return WritePly(path_, thin,
                    ascii_ ? PlyEncoding::kAscii : PlyEncoding::kBinary);
  }

 private:
  Rig rig_;
  std::optional<InstanceTable> instances_;
  std::optional<Trajectory> trajectory_;
  bool by_instance_ = false;
  double voxel_m_ = 0.01;
  int stride_ = 2;
  bool ascii_ = false;
  std::string path_;
  ColoredCloud cloud_;
};

}  // namespace

Status RegisterWritePointCloud(NodeRegistry& registry) {
  return registry.Register<WritePointCloud>();
}

}  // namespace rir::sources
