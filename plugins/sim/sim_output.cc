#include "plugins/sim/sim_output.h"

#include <yaml-cpp/yaml.h>

#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <cstring>
#include <deque>
#include <filesystem>
#include <future>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "engine/runtime/report.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/rig_sequence_writer.h"

namespace rir::sim {

std::string FormatPly(const Scene& scene) {
  const size_t n = scene.triangles.size();
  std::string out =
      "ply\nformat binary_little_endian 1.0\n"
      "comment rir simulator ground-truth mesh, world frame, metres\n"
      "element vertex " +
      std::to_string(3 * n) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face " +
      std::to_string(n) +
      "\nproperty list uchar int vertex_indices\nproperty int instance\n"
      "end_header\n";
  auto put = [&out](const void* p, size_t bytes) {
    out.append(static_cast<const char*>(p), bytes);  // x86: little endian
  };
  for (const Triangle& t : scene.triangles) {
    auto it = scene.instances.instances.find(t.instance_id);
    const cv::Vec3b bgr = it != scene.instances.instances.end()
                              ? it->second.color_bgr
                              : cv::Vec3b(128, 128, 128);
    const uint8_t rgb[3] = {bgr[2], bgr[1], bgr[0]};
    for (const auto& v : t.v) {
      const float xyz[3] = {v.x(), v.y(), v.z()};
      put(xyz, sizeof(xyz));
      put(rgb, 3);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const uint8_t three = 3;
    const int32_t idx[3] = {static_cast<int32_t>(3 * i),
                            static_cast<int32_t>(3 * i + 1),
                            static_cast<int32_t>(3 * i + 2)};
    put(&three, 1);
    put(idx, sizeof(idx));
    put(&scene.triangles[i].instance_id, 4);
  }
  return out;
}

cv::Mat DrawTopView(const Simulator& sim, double px_per_m) {
  const Place& place = sim.place();
  Eigen::AlignedBox2d box;
  for (const Room& r : place.rooms) {
    for (const auto& p : r.polygon_m) box.extend(p);
  }
  const double margin = 0.3;
  const int w = static_cast<int>((box.sizes().x() + 2 * margin) * px_per_m);
  const int h = static_cast<int>((box.sizes().y() + 2 * margin) * px_per_m);
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  // Image y grows downwards; world y upwards.
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(
        static_cast<int>((p.x() - box.min().x() + margin) * px_per_m),
        static_cast<int>((box.max().y() + margin - p.y()) * px_per_m));
  };
  for (const Room& r : place.rooms) {
    std::vector<cv::Point> poly;
    for (const auto& p : r.polygon_m) poly.push_back(px(p));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly},
                 cv::Scalar(225, 225, 225));
    cv::polylines(img, poly, true, cv::Scalar(0, 0, 0), 2);
  }
  for (const Opening& op : place.openings) {
    cv::circle(img, px(op.center_m),
               static_cast<int>(op.width_m / 2 * px_per_m),
               cv::Scalar(225, 225, 225), cv::FILLED);
  }
  for (const PlacedObject& o : sim.scene().objects) {
    const InstanceInfo* info = sim.scene().instances.Find(o.instance_id);
    for (const Part& part : o.parts) {
      const WorldBox b = PartBox(o, part);
      std::vector<cv::Point> corners;
      for (int k : {0, 1, 3, 2}) {
        const Eigen::Vector3d c =
            b.world_from_box * Eigen::Vector3d((k & 1 ? 1 : -1) * b.half_m.x(),
                                               (k & 2 ? 1 : -1) * b.half_m.y(),
                                               0);
        corners.push_back(px(c.head<2>()));
      }
      const cv::Vec3b col = info ? info->color_bgr : cv::Vec3b(128, 128, 128);
      cv::fillConvexPoly(img, corners, cv::Scalar(col[0], col[1], col[2]));
      cv::polylines(img, corners, true,
                    o.status == "new"     ? cv::Scalar(0, 0, 255)
                    : o.status == "moved" ? cv::Scalar(255, 0, 255)
                                          : cv::Scalar(60, 60, 60),
                    o.status == "new" || o.status == "moved" ? 2 : 1);
    }
  }
  const auto& route = sim.path().route;
  for (size_t i = 1; i < route.size(); ++i) {
    cv::line(img, px(route[i - 1]), px(route[i]), cv::Scalar(200, 120, 0), 1,
             cv::LINE_AA);
  }
  for (const auto& s : sim.path().stops)
    cv::circle(img, px(s), 3, cv::Scalar(200, 60, 0), cv::FILLED);
  cv::putText(img, place.name + " (" + PhaseName(sim.options().phase) + ")",
              {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  return img;
}

std::string FormatObjectPoses(const Scene& scene) {
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "format" << YAML::Value
    << "rir.sim_objects" << YAML::Key << "version" << YAML::Value << 1
    << YAML::Key << "phase" << YAML::Value << PhaseName(scene.phase)
    << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const PlacedObject& o : scene.objects) {
    const Eigen::Vector3d t = o.world_from_object.translation();
    const Eigen::Quaterniond q(o.world_from_object.rotation());
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value
      << o.instance_id << YAML::Key << "name" << YAML::Value << o.spec.id
      << YAML::Key << "status" << YAML::Value << o.status << YAML::Key << "t"
      << YAML::Value << YAML::Flow << YAML::BeginSeq << t.x() << t.y() << t.z()
      << YAML::EndSeq << YAML::Key << "q_xyzw" << YAML::Value << YAML::Flow
      << YAML::BeginSeq << q.x() << q.y() << q.z() << q.w() << YAML::EndSeq
      << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

Status WriteSimulation(const Simulator& sim, const std::string& out_dir,
                       const OutputOptions& options) {
  RigSequenceWriterOptions wopt;
  wopt.overwrite = options.overwrite;
  RIR_ASSIGN_OR_RETURN(auto writer,
                       RigSequenceWriter::Create(out_dir, sim.nominal_rig(),
                                                 sim.true_rig(), wopt));
  RIR_RETURN_IF_ERROR(writer->WriteInstances(sim.scene().instances));
  // Into the folder being written: it moves into place at Finish, and a
  // failure below removes it (out_dir stays as it was).
  const std::string dir = writer->write_path();
  RIR_RETURN_IF_ERROR(
      WriteFileAtomically(dir + "/place_mesh.ply", FormatPly(sim.scene())));
  RIR_RETURN_IF_ERROR(
      WriteImageAtomically(dir + "/top_view.png", DrawTopView(sim)));
  RIR_RETURN_IF_ERROR(WriteFileAtomically(dir + "/objects.yaml",
                                          FormatObjectPoses(sim.scene())));
  const int64_t total = sim.NumFrames();
  const int threads = std::max(1, options.threads);
  // Frames render on a pool, ahead of this thread, which writes them in
  // tick order (PNG encoding overlaps rendering). At most `window` frames
  // are in flight, which bounds memory.
  boost::asio::thread_pool pool(threads);
  const int64_t window = 2 * threads;
  std::deque<std::future<StatusOr<RigFrame>>> pending;
  int64_t next = 0;
  auto submit = [&] {
    auto task = std::make_shared<std::packaged_task<StatusOr<RigFrame>()>>(
        [&sim, tick = next] { return sim.RenderFrame(tick); });
    pending.push_back(task->get_future());
    boost::asio::post(pool, [task] { (*task)(); });
    ++next;
  };
  Status status = Status::Ok();
  for (int64_t tick = 0; tick < total && status.ok(); ++tick) {
    while (next < total && next - tick < window) submit();
    StatusOr<RigFrame> frame = pending.front().get();
    pending.pop_front();
    if (!frame.ok()) {
      status = frame.status().WithContext("frame " + std::to_string(tick));
    } else {
      status = writer->Write(frame.value());
      if (status.ok() && options.progress) options.progress(tick + 1, total);
    }
  }
  // On an error the frames still in flight finish before the pool goes.
  pool.join();
  RIR_RETURN_IF_ERROR(status);
  return writer->Finish();
}

}  // namespace rir::sim
