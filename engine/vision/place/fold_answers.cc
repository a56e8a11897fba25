#include "engine/vision/place/fold_answers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "engine/runtime/report.h"
#include "engine/vision/camera_model.h"
#include "engine/vision/io/annotation_bundle.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/place/keyframes.h"
#include "engine/vision/place/locate_object.h"
#include "engine/vision/place/object_library.h"
#include "engine/vision/place/place_manifest.h"

namespace rir {
namespace {

struct RunPose {
  Rigid3d world_from_base;
  bool flagged = true;
  int64_t run_tick = 0;  // names the run's label maps
};

// Sequence index -> refined pose of the run's frames.jsonl (a run of a
// range or stride of the sequence has its own ticks; the requests name
// sequence indices).
StatusOr<std::map<int64_t, RunPose>> ReadRunPoses(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": missing (not a test run folder)");
  std::map<int64_t, RunPose> poses;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      const auto& p = j.at("world_from_base");
      const auto& t = p.at("t");
      const auto& q = p.at("q_xyzw");
      RunPose r;
      r.world_from_base.translation = Eigen::Vector3d(
          t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
      r.world_from_base.rotation =
          Eigen::Quaterniond(q.at(3).get<double>(), q.at(0).get<double>(),
                             q.at(1).get<double>(), q.at(2).get<double>())
              .normalized();
      r.flagged = j.at("flagged").get<bool>();
      r.run_tick = j.at("tick").get<int64_t>();
      poses[j.value("sequence_index", r.run_tick)] = r;
    } catch (const nlohmann::json::exception& e) {
      return InvalidArgumentError(path + ":" + std::to_string(line_no) +
                                  ": not a frame record: " + e.what());
    }
  }
  return poses;
}

std::string Numbered(int64_t tick) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06lld.png", static_cast<long long>(tick));
  return name;
}

// Mean world point of `mask`'s pixels with valid depth (DepthToPointCloud);
// false when none.
bool Centroid(const Camera& cam, const Rigid3d& world_from_camera,
              const cv::Mat& depth, const cv::Mat& mask, Eigen::Vector3d* c) {
  StatusOr<cv::Mat> cloud = DepthToPointCloud(cam, depth);
  if (!cloud.ok()) return false;
  cv::Mat z;
  cv::extractChannel(*cloud, z, 2);
  const cv::Mat valid = mask & (z == z);  // NaN where the depth is invalid
  if (cv::countNonZero(valid) == 0) return false;
  const cv::Scalar mean = cv::mean(*cloud, valid);
  *c = world_from_camera * Eigen::Vector3d(mean[0], mean[1], mean[2]);
  return true;
}

struct NewObject {
  int32_t id;
  std::string category;
  Eigen::Vector3d centroid_world;
};

}  // namespace

StatusOr<FoldResult> FoldAnswers(const FoldOptions& o) {
  RIR_ASSIGN_OR_RETURN(PlaceManifestFile manifest, ReadPlaceManifest(o.place));
  const std::string hint = "graphs/build_place_model.yaml makes it";
  RIR_ASSIGN_OR_RETURN(const std::string instances_path,
                       manifest.Require("instances"));
  RIR_ASSIGN_OR_RETURN(const std::string rig_path, manifest.Require("rig"));
  RIR_ASSIGN_OR_RETURN(const std::string keyframes_dir,
                       manifest.Require("keyframes", hint));
  RIR_ASSIGN_OR_RETURN(const std::string objects_dir,
                       manifest.Require("objects", hint));
  RIR_ASSIGN_OR_RETURN(InstanceTable table, ReadInstanceTable(instances_path));
  RIR_ASSIGN_OR_RETURN(const Rig rig, ReadRigYaml(rig_path));
  const std::string answers =
      o.answers.empty() ? o.run + "/requests" : o.answers;
  RIR_ASSIGN_OR_RETURN(const AnnotationBundle bundle,
                       ReadAnnotationBundle(answers));
  const std::string sequence = o.sequence.empty() ? bundle.source : o.sequence;
  if (sequence.empty()) {
    return InvalidArgumentError(answers +
                                "/tasks.json records no source sequence; "
                                "give the test sequence (--sequence)");
  }
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                       OpenDataset(sequence, DatasetOptions{}));
  RIR_ASSIGN_OR_RETURN(const auto poses, ReadRunPoses(o.run + "/frames.jsonl"));
  std::vector<std::string> categories = bundle.categories;
  for (const auto& [id, info] : table.instances) {
    if (std::find(categories.begin(), categories.end(), info.category) ==
        categories.end()) {
      categories.push_back(info.category);
    }
  }
  // A category whose every known instance is unmovable names structure.
  auto movable_category = [&](const std::string& category) {
    bool known = false;
    for (const auto& [id, info] : table.instances) {
      if (info.category != category) continue;
      known = true;
      if (info.movable) return true;
    }
    return !known;
  };

  RIR_ASSIGN_OR_RETURN(ObjectLibrary library, LoadObjectLibrary(objects_dir));
  // The known movable instances of `category` that have a model.
  auto known_movable = [&](const std::string& category) {
    std::vector<int32_t> ids;
    for (const auto& [id, info] : table.instances) {
      if (info.category == category && info.movable &&
          library.Find(id) != nullptr) {
        ids.push_back(id);
      }
    }
    return ids;
  };
  std::map<int32_t, ObjectSighting> sightings;  // the best one per object

  FoldResult result;
  result.tasks = static_cast<int>(bundle.tasks.size());
  std::map<int64_t, std::vector<const AnnotationTask*>> by_tick;
  for (const AnnotationTask& t : bundle.tasks) by_tick[t.tick].push_back(&t);
  int32_t next_id =
      table.instances.empty() ? 1 : table.instances.rbegin()->first + 1;
  std::vector<NewObject> fresh;
  std::vector<AddedKeyframe> added;
  // Folded run label maps to rewrite: path -> map.
  std::map<std::string, cv::Mat> rewritten;
  for (const auto& [tick, tasks] : by_tick) {
    auto pose = poses.find(tick);
    if (pose == poses.end()) {
      return InvalidArgumentError(
          o.run + "/frames.jsonl: no frame of sequence index " +
          std::to_string(tick) + " (requested in " + answers + ")");
    }
    if (pose->second.flagged) {
      result.flagged_views += static_cast<int>(tasks.size());
      continue;
    }
    const Rigid3d& world_from_base = pose->second.world_from_base;
    const int64_t run_tick = pose->second.run_tick;
    std::vector<cv::Mat> folded(rig.cameras.size());
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      const std::string path =
          o.run + "/labels/" + rig.cameras[c].name + "/" + Numbered(run_tick);
      StatusOr<cv::Mat> run_labels = ReadLabelImage(path);
      folded[c] = run_labels.ok()
                      ? *run_labels
                      : cv::Mat::zeros(rig.cameras[c].height,
                                       rig.cameras[c].width, CV_32SC1);
    }
    bool any = false;
    StatusOr<RigFrame> frame = reader->ReadFrame(tick);
    if (!frame.ok()) {
      return frame.status().WithContext(sequence + ": tick " +
                                        std::to_string(tick));
    }
    for (const AnnotationTask* t : tasks) {
      const int cam = rig.FindCamera(t->camera);
      if (cam < 0) {
        return InvalidArgumentError(answers + "/tasks.json: task " + t->id +
                                    ": no camera '" + t->camera +
                                    "' in the place's rig");
      }
      const std::string doc_path = bundle.dir + "/" + t->annotation;
      RIR_ASSIGN_OR_RETURN(
          LabelMeDocument doc,
          ReadLabelMe(doc_path, LabelMeExpectation{"", t->width, t->height}));
      LabelMeDocument answer = doc;
      answer.shapes.clear();
      for (const LabelMeShape& s : doc.shapes) {
        if (CanonicalCategory(s.label, {}) != kUnansweredLabel) {
          answer.shapes.push_back(s);
        }
      }
      if (answer.shapes.empty()) {
        ++result.unanswered_views;
        continue;
      }
      RIR_ASSIGN_OR_RETURN(RasterizedLabelMe raster,
                           RasterizeLabelMe(answer, doc_path));
      const Camera& camera = rig.cameras[static_cast<size_t>(cam)];
      const Rigid3d world_from_camera =
          world_from_base * camera.base_from_camera;
      const cv::Mat run = folded[static_cast<size_t>(cam)].clone();
      std::optional<LiftedFeatures> features;  // of the view, when needed
      std::map<int32_t, cv::Mat> answered;     // id -> its answered pixels
      for (const auto& [local, label] : raster.labels) {
        const cv::Mat mask = raster.ids == local;
        const std::string category = CanonicalCategory(label, categories);
        // The run's majority label under the answer.
        std::map<int32_t, int64_t> votes;
        const int64_t area = cv::countNonZero(mask);
        for (int v = 0; v < mask.rows; ++v) {
          for (int u = 0; u < mask.cols; ++u) {
            if (mask.at<uint8_t>(v, u) && run.at<int32_t>(v, u) != 0) {
              ++votes[run.at<int32_t>(v, u)];
            }
          }
        }
        int32_t id = 0;
        for (const auto& [known, count] : votes) {
          const InstanceInfo* info = table.Find(known);
          if (2 * count >= area && info != nullptr &&
              info->category == category) {
            id = known;
          }
        }
        // A known movable object in the region: which, and where now.
        const InstanceInfo* confirmed = id != 0 ? table.Find(id) : nullptr;
        const std::vector<int32_t> candidates =
            id == 0 ? known_movable(category)
            : confirmed != nullptr && confirmed->movable &&
                    library.Find(id) != nullptr
                ? std::vector<int32_t>{id}
                : std::vector<int32_t>{};
        if (!candidates.empty()) {
          const RgbdImage& image = frame->images[static_cast<size_t>(cam)];
          if (!features) {
            RIR_ASSIGN_OR_RETURN(
                features,
                ExtractLiftedSift(camera, image.color, image.depth, o.sift));
          }
          const std::optional<ObjectSighting> seen = LocateKnownObject(
              library, candidates, *features, mask, world_from_camera);
          if (seen) {
            if (id == 0) ++result.relocated;
            id = seen->id;
            auto it = sightings.find(id);
            if (it == sightings.end() || seen->inliers > it->second.inliers) {
              sightings[id] = *seen;
            }
          }
        }
        if (id != 0) {
          ++result.confirmed;
        } else {
          Eigen::Vector3d centroid;
          const bool placed = Centroid(
              camera, world_from_camera,
              frame->images[static_cast<size_t>(cam)].depth, mask, &centroid);
          for (const NewObject& n : fresh) {
            if (placed && n.category == category &&
                (n.centroid_world - centroid).norm() <= kSameObjectM) {
              id = n.id;
            }
          }
          if (id == 0) {
            id = next_id++;
            InstanceInfo info;
            info.id = id;
            info.category = category;
            info.movable = movable_category(category);
            info.color_bgr = DefaultInstanceColor(id);
            table.instances[id] = info;
            result.new_ids.push_back(id);
            if (placed) fresh.push_back({id, category, centroid});
          }
        }
        folded[static_cast<size_t>(cam)].setTo(id, mask);
        cv::Mat& where = answered[id];
        where = where.empty() ? mask.clone() : (where | mask);
      }
      // The answer says where its instances are in the view: the run's
      // pixels of them elsewhere were wrong (a moved object's label grown
      // onto the floor it stood on) and are left without a label.
      for (const auto& [id, where] : answered) {
        cv::Mat& labels = folded[static_cast<size_t>(cam)];
        labels.setTo(0, (labels == id) & ~where);
      }
      rewritten[o.run + "/labels/" + t->camera + "/" + Numbered(run_tick)] =
          folded[static_cast<size_t>(cam)];
      ++result.answered_views;
      any = true;
    }
    if (!any) continue;
    AddedKeyframe k;
    k.source_tick = tick;
    k.world_from_base = world_from_base;
    k.images = frame->images;
    k.labels = folded;
    added.push_back(std::move(k));
  }
  if (added.empty()) return result;  // nothing answered yet: nothing changes

  // The new objects' models, from the answered frames.
  InstanceTable fresh_table;
  for (int32_t id : result.new_ids) {
    fresh_table.instances[id] = table.instances.at(id);
  }
  for (const auto& [id, seen] : sightings) {
    if (seen.moved_m < kMovedM && seen.turned_deg < kMovedDeg) continue;
    for (ObjectModel& m : library.objects) {
      if (m.id == id) MoveObjectModel(seen.now_from_training, &m);
    }
    result.moved_ids.push_back(id);
  }
  ObjectLibraryBuilder builder(fresh_table, ObjectLibraryOptions{});
  for (const AddedKeyframe& k : added) {
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      cv::Mat ids = cv::Mat::zeros(k.labels[c].size(), CV_32SC1);
      for (int32_t id : result.new_ids) ids.setTo(id, k.labels[c] == id);
      RIR_RETURN_IF_ERROR(builder.AddImage(
          ImageKey{k.source_tick, static_cast<int>(c)}, rig.cameras[c],
          k.world_from_base * rig.cameras[c].base_from_camera,
          k.images[c].color, k.images[c].depth, ids));
    }
  }
  RIR_ASSIGN_OR_RETURN(ObjectLibrary models, builder.Finish());
  for (ObjectModel& m : models.objects) {
    library.objects.push_back(std::move(m));
    ++result.objects_added;
  }
  std::sort(
      library.objects.begin(), library.objects.end(),
      [](const ObjectModel& a, const ObjectModel& b) { return a.id < b.id; });

  // Writes: place.yaml goes first, so an interrupted fold leaves a place
  // that says it is incomplete rather than one that lies.
  RIR_RETURN_IF_ERROR(RemovePlaceManifest(o.place));
  for (const auto& [path, map] : rewritten) {
    RIR_ASSIGN_OR_RETURN(std::string png, EncodeLabelPng(map, path));
    RIR_RETURN_IF_ERROR(WriteFileAtomically(path, png));
  }
  RIR_RETURN_IF_ERROR(WriteInstanceTable(table, o.run + "/instances.yaml"));
  RIR_RETURN_IF_ERROR(SaveObjectLibrary(library, objects_dir));
  const std::string note =
      "rir place fold: " + std::to_string(result.answered_views) +
      " answered views of " + o.run;
  RIR_RETURN_IF_ERROR(AppendKeyframes(keyframes_dir, added, table, note));
  result.keyframes_added = static_cast<int>(added.size());
  RIR_RETURN_IF_ERROR(WriteInstanceTable(table, instances_path));
  for (PlaceEntry& e : manifest.entries) {
    if (e.name == "objects")
      e.count = static_cast<int64_t>(library.objects.size());
    if (e.name == "keyframes" && e.count >= 0)
      e.count += result.keyframes_added;
  }
  RIR_RETURN_IF_ERROR(
      WritePlaceManifest(o.place, manifest.made_by + "; " + note,
                         manifest.sequence, manifest.entries, manifest.frames));
  return result;
}

}  // namespace rir
