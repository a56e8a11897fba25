// librir_sfm.so: panoramic RGB-D structure from motion (paper §4.3).
#include "engine/runtime/plugin_abi.h"
#include "engine/runtime/type_codec.h"
#include "engine/vision/io/vision_types_io.h"
#include "plugins/sfm/pipeline/keypoints.h"
#include "plugins/sfm/nodes.h"

RIR_PLUGIN("sfm: panoramic RGB-D structure from motion") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(registry.types().Register(
      {rir::TypeKey<rir::sfm::FrameKeypoints>(),
       "lifted SIFT keypoints of one rig frame", nullptr, nullptr}));
  rir::TypeInfo cloud{rir::TypeKey<rir::ColoredCloud>(), "coloured point cloud",
                      nullptr, nullptr};
  // Bytes for the run cache: points by their bits, then the colours.
  rir::SetCodec<rir::ColoredCloud>(
      &cloud,
      [](const rir::ColoredCloud& c, rir::ByteWriter& w) {
        w.U64(c.points.size());
        for (const Eigen::Vector3d& p : c.points) {
          w.F64(p.x()), w.F64(p.y()), w.F64(p.z());
        }
        w.U64(c.colors_bgr.size());
        for (const cv::Vec3b& b : c.colors_bgr) w.Raw(b.val, 3);
      },
      [](rir::ByteReader& r, rir::ColoredCloud* c) {
        c->points.resize(r.Count(24));
        for (Eigen::Vector3d& p : c->points) {
          const double x = r.F64(), y = r.F64(), z = r.F64();
          p = Eigen::Vector3d(x, y, z);
        }
        c->colors_bgr.resize(r.Count(3));
        for (cv::Vec3b& b : c->colors_bgr) r.Raw(b.val, 3);
        return r.ok();
      });
  RIR_RETURN_IF_ERROR(registry.types().Register(std::move(cloud)));
  RIR_RETURN_IF_ERROR(rir::sfm::RegisterKeypointsNode(registry));
  RIR_RETURN_IF_ERROR(rir::sfm::RegisterPanoramicSfmNode(registry));
  RIR_RETURN_IF_ERROR(rir::sfm::RegisterWriteSfmNode(registry));
  return rir::Status::Ok();
}
