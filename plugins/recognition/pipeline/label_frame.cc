#include "plugins/recognition/pipeline/label_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/vision/geometry/surface_normals.h"
#include "engine/vision/labels/label_lookup.h"

namespace rir::recognition {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

// Sum of absolute BGR differences between test colour `a` and the source
// colour `b` in the test's light: `b` times the gain of pixel column u of
// the row's gain blocks `g` (LightingGain; nullptr = no correction),
// saturated as a pixel.
int ColorDifference(const cv::Vec3b& a, const cv::Vec3b& b, const cv::Vec3f* g,
                    int u) {
  int diff = 0;
  for (int k = 0; k < 3; ++k) {
    const int source =
        g == nullptr
            ? b[k]
            : cv::saturate_cast<uint8_t>(b[k] * g[u / kGainBlockPx][k]);
    diff += std::abs(a[k] - source);
  }
  return diff;
}

// Keyframe labels of one test view that pass depth and colour (item 1);
// `free_space` becomes 1 where more keyframes saw through the test point
// than saw it, `surface` where more saw it than saw through it; `structure` 1
// where a keyframe saw the point on unmovable structure (depth alone: the
// colour test may fail on texture or light).
StatusOr<std::vector<cv::Mat>> WarpKeyframes(
    const TestPlace& place, const Camera& cam, const Rigid3d& world_from_camera,
    const RgbdImage& image, const LabelFrameOptions& o, cv::Mat* free_space,
    cv::Mat* structure, cv::Mat* surface) {
  const std::vector<KeyframeOverlap> overlap = place.index.Query(
      cam, world_from_camera, 1, static_cast<size_t>(o.max_keyframes));
  const int window = std::max(
      3, static_cast<int>(std::lround(o.lighting_window * cam.width)) | 1);
  const int max_sum = static_cast<int>(std::floor(3.0 * o.max_color_diff));
  const bool keyframe_unmovable = o.background != BackgroundSource::kRender;
  std::vector<cv::Mat> votes;
  const LookupView to{&cam,        world_from_camera,
                      image.depth, image.color,
                      cv::Mat(),   SurfaceNormals(cam, image.depth)};
  // Seen minus seen-through counts per pixel.
  cv::Mat balance = cv::Mat::zeros(image.depth.size(), CV_16SC1);
  cv::Mat through = cv::Mat::zeros(image.depth.size(), CV_8UC1);
  *structure = cv::Mat::zeros(image.depth.size(), CV_8UC1);
  for (const KeyframeOverlap& kf : overlap) {
    RIR_ASSIGN_OR_RETURN(const LookupView from,
                         place.KeyframeView(kf.frame, kf.camera));
    if (from.labels.empty()) continue;
    SourcePixels px;
    RIR_ASSIGN_OR_RETURN(
        int64_t seen,
        LookUpSourcePixels(
            from, to, DepthTolerance{o.max_relative_depth_diff, 0.0}, &px));
    cv::add(balance, cv::Scalar(1), balance, px.seen, CV_16SC1);
    cv::subtract(balance, cv::Scalar(1), balance, px.free, CV_16SC1);
    through.setTo(1, px.free);
    if (seen == 0) continue;
    const cv::Mat gain =
        o.correct_lighting
            ? LightingGain(image.color, px.color, px.seen, window)
            : cv::Mat();
    cv::Mat vote = cv::Mat::zeros(image.depth.size(), CV_32SC1);
    for (int v = 0; v < vote.rows; ++v) {
      const uint8_t* s = px.seen.ptr<uint8_t>(v);
      const int32_t* l = px.labels.ptr<int32_t>(v);
      const cv::Vec3b* a = image.color.ptr<cv::Vec3b>(v);
      const cv::Vec3b* b = px.color.ptr<cv::Vec3b>(v);
      const cv::Vec3f* g =
          gain.empty() ? nullptr : gain.ptr<cv::Vec3f>(v / kGainBlockPx);
      int32_t* out = vote.ptr<int32_t>(v);
      uint8_t* st = structure->ptr<uint8_t>(v);
      for (int u = 0; u < vote.cols; ++u) {
        if (!s[u] || l[u] == 0) continue;
        if (place.IsUnmovable(l[u])) {
          st[u] = 1;
          if (!keyframe_unmovable) continue;
        }
        if (ColorDifference(a[u], b[u], g, u) <= max_sum) out[u] = l[u];
      }
    }
    votes.push_back(std::move(vote));
  }
  *free_space = through & (balance < 0);
  *surface = balance > 0;
  return votes;
}

}  // namespace

std::vector<uint8_t> ContradictedByStay(
    const std::vector<cv::Mat>& warped,
    const std::vector<RecognizedObject>& objects, const LabelFrameOptions& o) {
  std::vector<uint8_t> out(objects.size(), 0);
  if (objects.empty()) return out;
  int64_t total = 0;
  std::map<int32_t, int64_t> stayed;
  for (const RecognizedObject& obj : objects) stayed[obj.id] = 0;
  for (const cv::Mat& w : warped) {
    total += static_cast<int64_t>(w.total());
    for (int v = 0; v < w.rows; ++v) {
      const int32_t* id = w.ptr<int32_t>(v);
      for (int u = 0; u < w.cols; ++u) {
        if (id[u] == 0) continue;
        auto it = stayed.find(id[u]);
        if (it != stayed.end()) ++it->second;
      }
    }
  }
  for (size_t k = 0; k < objects.size(); ++k) {
    out[k] = objects[k].moved_m > o.stay_max_moved_m &&
             static_cast<double>(stayed[objects[k].id]) >=
                 o.stay_min_share * static_cast<double>(total);
  }
  return out;
}

int64_t MarkModelFreeSpace(const BackgroundModel& model, const Camera& cam,
                           const Rigid3d& world_from_camera,
                           const cv::Mat& depth, const cv::Mat& labels,
                           const cv::Mat& keyframe_surface,
                           const cv::Mat& rendered_depth,
                           const LabelFrameOptions& o, cv::Mat* free_space) {
  const int step = std::max(1, o.free_step_px);
  int64_t added = 0;
  const double margin_m = o.free_margin_voxels * model.resolution_m();
  // In front of the rendered structure, beyond the depth agreement and the
  // margin: a wall's own voxels that grazing rays carved are not free.
  auto in_front = [&](int v, int u) {
    if (rendered_depth.empty()) return true;
    const float e = rendered_depth.at<float>(v, u);
    // Nothing rendered: the model holds no structure along the ray, so its
    // free voxels there are not trusted either.
    return e > 0.0f &&
           depth.at<float>(v, u) < e - o.max_relative_depth_diff * e - margin_m;
  };
  // Asked: unlabelled, with depth, and no keyframe's surface (a keyframe
  // a fold added sees the answered object where training saw free space).
  auto asked = [&](int v, int u) {
    return labels.at<int32_t>(v, u) == 0 && depth.at<float>(v, u) > 0.0f &&
           (keyframe_surface.empty() ||
            keyframe_surface.at<uint8_t>(v, u) == 0);
  };
  for (int v0 = 0; v0 < depth.rows; v0 += step) {
    for (int u0 = 0; u0 < depth.cols; u0 += step) {
      // The block's first unlabelled pixel with depth asks for the block.
      int qu = -1, qv = -1;
      for (int v = v0; v < std::min(v0 + step, depth.rows) && qu < 0; ++v) {
        for (int u = u0; u < std::min(u0 + step, depth.cols); ++u) {
          if (asked(v, u) && in_front(v, u)) {
            qu = u, qv = v;
            break;
          }
        }
      }
      if (qu < 0) continue;
      if (model.QueryPixel(cam, world_from_camera, qu, qv,
                           depth.at<float>(qv, qu),
                           o.free_margin_voxels) != BackgroundSpace::kFree) {
        continue;
      }
      for (int v = v0; v < std::min(v0 + step, depth.rows); ++v) {
        uint8_t* f = free_space->ptr<uint8_t>(v);
        for (int u = u0; u < std::min(u0 + step, depth.cols); ++u) {
          if (!asked(v, u) || !in_front(v, u)) continue;
          added += f[u] == 0;
          f[u] = 1;
        }
      }
    }
  }
  return added;
}

namespace {

// Item 3: the background model's labels where its render agrees with the
// test view in depth and (lighting-corrected) colour.
// `rendered_depth` receives the render's depth.
cv::Mat RenderVotes(const BackgroundRenderer& background,
                    const TestPlace& place, const Camera& cam,
                    const Rigid3d& world_from_camera, const RgbdImage& image,
                    const LabelFrameOptions& o, cv::Mat* rendered_depth) {
  BackgroundRender r;
  background.Render(cam, world_from_camera, &r);
  *rendered_depth = r.depth;
  cv::Mat agree = cv::Mat::zeros(image.depth.size(), CV_8UC1);
  for (int v = 0; v < agree.rows; ++v) {
    const float* d = image.depth.ptr<float>(v);
    const float* e = r.depth.ptr<float>(v);
    const int32_t* id = r.instance.ptr<int32_t>(v);
    uint8_t* a = agree.ptr<uint8_t>(v);
    for (int u = 0; u < agree.cols; ++u) {
      if (!(d[u] > 0.0f) || !(e[u] > 0.0f) || id[u] == 0) continue;
      a[u] = std::abs(e[u] - d[u]) <=
             o.max_relative_depth_diff * std::min(e[u], d[u]);
    }
  }
  const int window = std::max(
      3, static_cast<int>(std::lround(o.lighting_window * cam.width)) | 1);
  const cv::Mat gain = o.correct_lighting
                           ? LightingGain(image.color, r.color, agree, window)
                           : cv::Mat();
  const int max_sum = static_cast<int>(std::floor(3.0 * o.max_color_diff));
  cv::Mat vote = cv::Mat::zeros(image.depth.size(), CV_32SC1);
  for (int v = 0; v < vote.rows; ++v) {
    const uint8_t* a = agree.ptr<uint8_t>(v);
    const int32_t* id = r.instance.ptr<int32_t>(v);
    const cv::Vec3b* t = image.color.ptr<cv::Vec3b>(v);
    const cv::Vec3b* c = r.color.ptr<cv::Vec3b>(v);
    const cv::Vec3f* g =
        gain.empty() ? nullptr : gain.ptr<cv::Vec3f>(v / kGainBlockPx);
    int32_t* out = vote.ptr<int32_t>(v);
    for (int u = 0; u < vote.cols; ++u) {
      if (!a[u] || !place.IsUnmovable(id[u])) continue;
      if (ColorDifference(t[u], c[u], g, u) <= max_sum) out[u] = id[u];
    }
  }
  return vote;
}

struct ObjectCandidate {
  RecognizedObject object;
  int object_index = 0;
};

// Item 2 on one camera's unlabelled keypoints.
StatusOr<std::vector<ObjectCandidate>> MatchObjects(
    const TestPlace& place, const LiftedFeatures& f, const cv::Mat& labelled,
    const Rigid3d& world_from_camera, int camera, const LabelFrameOptions& o) {
  std::vector<ObjectCandidate> out;
  if (place.object_index == nullptr || place.object_index->size() < 2) {
    return out;
  }
  std::vector<int> rows;
  for (size_t i = 0; i < f.keypoints.size(); ++i) {
    const cv::Point p(cvRound(f.keypoints[i].pt.x),
                      cvRound(f.keypoints[i].pt.y));
    if (p.x < 0 || p.y < 0 || p.x >= labelled.cols || p.y >= labelled.rows) {
      continue;
    }
    if (labelled.at<int32_t>(p) == 0) rows.push_back(static_cast<int>(i));
  }
  if (rows.size() < static_cast<size_t>(o.min_object_inliers)) return out;
  cv::Mat query(static_cast<int>(rows.size()), f.descriptors.cols,
                f.descriptors.type());
  for (size_t k = 0; k < rows.size(); ++k) {
    f.descriptors.row(rows[k]).copyTo(query.row(static_cast<int>(k)));
  }
  RIR_ASSIGN_OR_RETURN(
      const std::vector<std::vector<ObjectDescriptorIndex::Match>> knn,
      place.object_index->Query(query, 2));
  // (object, cluster) -> correspondences world point now <-> cluster point.
  std::map<std::pair<int, int>, std::pair<std::vector<Eigen::Vector3d>,
                                          std::vector<Eigen::Vector3d>>>
      groups;
  for (size_t k = 0; k < knn.size(); ++k) {
    const auto& m = knn[k];
    if (m.size() < 2 || !(m[0].distance < o.object_ratio * m[1].distance)) {
      continue;
    }
    const ObjectDescriptorIndex::Entry& e = m[0].entry;
    const ObjectCluster& cl =
        place.library.objects[static_cast<size_t>(e.object)]
            .clusters[static_cast<size_t>(e.cluster)];
    auto& g = groups[{e.object, e.cluster}];
    g.first.push_back(world_from_camera *
                      f.points_camera[static_cast<size_t>(rows[k])]);
    g.second.push_back(cl.points[static_cast<size_t>(e.point)].cast<double>());
  }
  PairwiseOptions pw;
  pw.ransac.max_error = o.object_max_error_m;
  pw.min_inliers = o.min_object_inliers;
  pw.min_inlier_ratio = 0.3;
  pw.max_rmse_m = o.object_max_error_m;
  pw.min_spread_m = 0.02;
  std::map<int, ObjectCandidate> best;  // per object
  for (const auto& [key, g] : groups) {
    if (g.first.size() < static_cast<size_t>(o.min_object_inliers)) continue;
    const PairwiseAlignment a = AlignCorrespondences(g.first, g.second, pw);
    if (!a.success) continue;
    const ObjectModel& model =
        place.library.objects[static_cast<size_t>(key.first)];
    const ObjectCluster& cl = model.clusters[static_cast<size_t>(key.second)];
    // a_from_b = world_now_from_cluster; motion = now_from_training.
    const Rigid3d motion = a.a_from_b * cl.world_from_cluster.Inverse();
    ObjectCandidate c;
    c.object_index = key.first;
    c.object.id = model.id;
    c.object.category = model.category;
    c.object.camera = camera;
    c.object.cluster = key.second;
    c.object.matches = static_cast<int>(g.first.size());
    c.object.inliers = a.num_inliers();
    c.object.rmse_m = a.rmse_m;
    c.object.now_from_training = motion;
    c.object.world_from_object = motion * model.box.world_from_object;
    c.object.moved_m = (c.object.world_from_object.translation -
                        model.box.world_from_object.translation)
                           .norm();
    auto it = best.find(key.first);
    if (it == best.end() || c.object.inliers > it->second.object.inliers) {
      best[key.first] = c;
    }
  }
  for (auto& [id, c] : best) out.push_back(std::move(c));
  return out;
}

// Twins matched to the same place: keep the one that moved least.
void ResolveLookAlikes(const TestPlace& place,
                       std::vector<ObjectCandidate>* objects) {
  std::vector<bool> drop(objects->size(), false);
  for (size_t i = 0; i < objects->size(); ++i) {
    for (size_t j = i + 1; j < objects->size(); ++j) {
      const RecognizedObject& a = (*objects)[i].object;
      const RecognizedObject& b = (*objects)[j].object;
      const ObjectModel& ma =
          place.library
              .objects[static_cast<size_t>((*objects)[i].object_index)];
      if (!std::binary_search(ma.look_alikes.begin(), ma.look_alikes.end(),
                              b.id)) {
        continue;
      }
      const double apart =
          (a.world_from_object.translation - b.world_from_object.translation)
              .norm();
      if (apart > 0.5 * ma.box.size_m.maxCoeff()) continue;  // both present
      (a.moved_m <= b.moved_m ? drop[j] : drop[i]) = true;
    }
  }
  std::vector<ObjectCandidate> kept;
  for (size_t i = 0; i < objects->size(); ++i) {
    if (!drop[i]) kept.push_back(std::move((*objects)[i]));
  }
  *objects = std::move(kept);
}

// Pixels of the view whose measured point lies in the object's posed box.
cv::Mat ObjectMask(const ObjectModel& model, const RecognizedObject& object,
                   const Camera& cam, const Rigid3d& world_from_camera,
                   const cv::Mat& depth, double margin_m, int64_t* count) {
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_32SC1);
  const Rigid3d object_from_camera =
      object.world_from_object.Inverse() * world_from_camera;
  const Eigen::Matrix3d r = object_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d t = object_from_camera.translation;
  const Eigen::Vector3d half =
      model.box.size_m / 2.0 + Eigen::Vector3d::Constant(margin_m);
  for (int v = 0; v < depth.rows; ++v) {
    const float* d = depth.ptr<float>(v);
    int32_t* o = out.ptr<int32_t>(v);
    for (int u = 0; u < depth.cols; ++u) {
      if (!(d[u] > 0.0f) || !std::isfinite(d[u])) continue;
      const Eigen::Vector3d p =
          r * Eigen::Vector3d(d[u] * (u - cam.cx) / cam.fx,
                              d[u] * (v - cam.cy) / cam.fy, d[u]) +
          t;
      if ((p.cwiseAbs().array() <= half.array()).all()) {
        o[u] = object.id;
        ++*count;
      }
    }
  }
  return out;
}

}  // namespace

cv::Mat LightingGain(const cv::Mat& target_color, const cv::Mat& source_color,
                     const cv::Mat& seen, int window_px) {
  const int b = kGainBlockPx;
  const cv::Size blocks((target_color.cols + b - 1) / b,
                        (target_color.rows + b - 1) / b);
  cv::Mat sum_t = cv::Mat::zeros(blocks, CV_32FC3);
  cv::Mat sum_s = cv::Mat::zeros(blocks, CV_32FC3);
  for (int v = 0; v < seen.rows; ++v) {
    const uint8_t* s = seen.ptr<uint8_t>(v);
    const cv::Vec3b* t = target_color.ptr<cv::Vec3b>(v);
    const cv::Vec3b* c = source_color.ptr<cv::Vec3b>(v);
    cv::Vec3f* bt = sum_t.ptr<cv::Vec3f>(v / b);
    cv::Vec3f* bs = sum_s.ptr<cv::Vec3f>(v / b);
    for (int u = 0; u < seen.cols; ++u) {
      if (!s[u]) continue;
      for (int k = 0; k < 3; ++k) {
        bt[u / b][k] += t[u][k];
        bs[u / b][k] += c[u][k];
      }
    }
  }
  const int w = std::max(1, window_px / b) | 1;
  cv::boxFilter(sum_t, sum_t, -1, cv::Size(w, w), cv::Point(-1, -1), false);
  cv::boxFilter(sum_s, sum_s, -1, cv::Size(w, w), cv::Point(-1, -1), false);
  cv::Mat gain;
  cv::divide(sum_t + cv::Scalar::all(8.0), sum_s + cv::Scalar::all(8.0), gain);
  return gain;
}

StatusOr<FrameLabelling> LabelFrame(const TestPlace& place,
                                    const std::vector<RgbdImage>& images,
                                    const std::vector<LiftedFeatures>& features,
                                    const Rigid3d& world_from_base,
                                    const LabelFrameOptions& o,
                                    const BackgroundRenderer* background) {
  const Rig& rig = place.keyframes.rig;
  if (images.size() != rig.cameras.size() ||
      features.size() != rig.cameras.size()) {
    return InvalidArgumentError("frame does not fit the place's rig");
  }
  if (o.background != BackgroundSource::kKeyframes && background == nullptr) {
    return InvalidArgumentError(
        "background subtraction from the render needs the place's background "
        "model");
  }
  FrameLabelling out;
  const size_t n = rig.cameras.size();
  std::vector<std::vector<cv::Mat>> votes(n);
  std::vector<cv::Mat> warped(n);
  out.free_space.resize(n);
  std::vector<cv::Mat> structure(n), surface(n), rendered_depth(n);
  auto start = std::chrono::steady_clock::now();
  // The cameras in parallel (each reads the place and writes its own maps).
  std::vector<Status> errors(n);
  cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const size_t c = static_cast<size_t>(i);
      const Camera& cam = rig.cameras[c];
      StatusOr<std::vector<cv::Mat>> v = WarpKeyframes(
          place, cam, world_from_base * cam.base_from_camera, images[c], o,
          &out.free_space[c], &structure[c], &surface[c]);
      if (!v.ok()) {
        errors[c] = v.status();
        continue;
      }
      votes[c] = std::move(*v);
      if (o.background != BackgroundSource::kKeyframes) {
        cv::Mat rendered = RenderVotes(*background, place, cam,
                                       world_from_base * cam.base_from_camera,
                                       images[c], o, &rendered_depth[c]);
        for (int k = 0; k < o.render_votes; ++k) votes[c].push_back(rendered);
      }
      MajorityVote(votes[c], o.min_votes, images[c].depth.size(), &warped[c]);
    }
  });
  for (size_t c = 0; c < n; ++c) {
    if (!errors[c].ok())
      return errors[c].WithContext("camera " + rig.cameras[c].name);
  }
  out.warp_s = Seconds(start);
  start = std::chrono::steady_clock::now();
  std::vector<ObjectCandidate> objects;
  if (o.recognize_objects) {
    for (size_t c = 0; c < n; ++c) {
      RIR_ASSIGN_OR_RETURN(
          std::vector<ObjectCandidate> found,
          MatchObjects(place, features[c], warped[c],
                       world_from_base * rig.cameras[c].base_from_camera,
                       static_cast<int>(c), o));
      for (ObjectCandidate& f : found) {
        auto same = std::find_if(objects.begin(), objects.end(),
                                 [&](const ObjectCandidate& x) {
                                   return x.object.id == f.object.id;
                                 });
        if (same == objects.end()) {
          objects.push_back(std::move(f));
        } else if (f.object.inliers > same->object.inliers) {
          *same = std::move(f);
        }
      }
    }
    ResolveLookAlikes(place, &objects);
    std::vector<RecognizedObject> found;
    for (const ObjectCandidate& obj : objects) found.push_back(obj.object);
    const std::vector<uint8_t> drop = ContradictedByStay(warped, found, o);
    std::vector<ObjectCandidate> kept;
    for (size_t k = 0; k < objects.size(); ++k) {
      if (drop[k]) {
        ++out.contradicted_objects;
      } else {
        kept.push_back(std::move(objects[k]));
      }
    }
    objects = std::move(kept);
  }
  out.labels.resize(n);
  for (size_t c = 0; c < n; ++c) {
    const Camera& cam = rig.cameras[c];
    std::vector<cv::Mat> maps = votes[c];
    std::vector<int> weights(maps.size(), 1);
    for (ObjectCandidate& obj : objects) {
      int64_t count = 0;
      cv::Mat mask = ObjectMask(
          place.library.objects[static_cast<size_t>(obj.object_index)],
          obj.object, cam, world_from_base * cam.base_from_camera,
          images[c].depth, o.box_margin_m, &count);
      // The mask covers foreground only: a pixel a keyframe saw on
      // unmovable structure at its depth is the floor or wall the box
      // frame cuts (the floor where a moved object stood, around a box
      // whose frame is larger than it), not the object.
      for (int v = 0; v < mask.rows; ++v) {
        int32_t* m = mask.ptr<int32_t>(v);
        const uint8_t* st = structure[c].ptr<uint8_t>(v);
        for (int u = 0; u < mask.cols; ++u) {
          if (m[u] != 0 && st[u] != 0) {
            m[u] = 0;
            --count;
          }
        }
      }
      if (count == 0) continue;
      obj.object.mask_pixels += count;
      maps.push_back(std::move(mask));
      weights.push_back(o.object_votes);
    }
    if (maps.size() == votes[c].size()) {
      out.labels[c] = warped[c];  // no object in view: the warp's vote
    } else {
      MajorityVote(maps, weights, o.min_votes, images[c].depth.size(),
                   &out.labels[c]);
    }
    const cv::Mat& l = out.labels[c];
    for (int v = 0; v < l.rows; ++v) {
      const int32_t* id = l.ptr<int32_t>(v);
      const int32_t* w = warped[c].ptr<int32_t>(v);
      const float* d = images[c].depth.ptr<float>(v);
      for (int u = 0; u < l.cols; ++u) {
        if (id[u] == 0) {
          if (d[u] > 0.0f) ++out.unlabelled_pixels;
        } else if (w[u] == id[u]) {
          (place.IsUnmovable(id[u]) ? out.background_pixels
                                    : out.stayed_pixels)++;
        } else {
          ++out.object_pixels;
        }
      }
    }
  }
  for (ObjectCandidate& obj : objects) out.objects.push_back(obj.object);
  out.objects_s = Seconds(start);
  if (o.model_free_space && o.background != BackgroundSource::kKeyframes) {
    start = std::chrono::steady_clock::now();
    std::vector<int64_t> added(n, 0);
    cv::parallel_for_(
        cv::Range(0, static_cast<int>(n)), [&](const cv::Range& r) {
          for (int i = r.start; i < r.end; ++i) {
            const size_t c = static_cast<size_t>(i);
            const Camera& cam = rig.cameras[c];
            added[c] =
                MarkModelFreeSpace(background->model(), cam,
                                   world_from_base * cam.base_from_camera,
                                   images[c].depth, out.labels[c], surface[c],
                                   rendered_depth[c], o, &out.free_space[c]);
          }
        });
    for (int64_t a : added) out.model_free_pixels += a;
    out.warp_s += Seconds(start);
  }
  for (const cv::Mat& f : out.free_space)
    out.free_pixels += cv::countNonZero(f);
  return out;
}

}  // namespace rir::recognition
