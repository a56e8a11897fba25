#include "engine/vision/io/vision_types_codec.h"

#include <functional>
#include <string>
#include <vector>

#include "engine/runtime/type_codec.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/types.h"

namespace rir {

namespace {

void Put(ByteWriter& w, const Rigid3d& p) {
  const Eigen::Quaterniond& q = p.rotation;
  w.F64(q.w()), w.F64(q.x()), w.F64(q.y()), w.F64(q.z());
  w.F64(p.translation.x()), w.F64(p.translation.y()), w.F64(p.translation.z());
}
// Members set directly: the constructor's normalisation could change bits.
void Get(ByteReader& r, Rigid3d* p) {
  const double w = r.F64(), x = r.F64(), y = r.F64(), z = r.F64();
  p->rotation = Eigen::Quaterniond(w, x, y, z);
  const double tx = r.F64(), ty = r.F64(), tz = r.F64();
  p->translation = Eigen::Vector3d(tx, ty, tz);
}

void Put(ByteWriter& w, const Camera& c) {
  w.Str(c.name), w.I32(c.width), w.I32(c.height);
  w.F64(c.fx), w.F64(c.fy), w.F64(c.cx), w.F64(c.cy);
  w.F64(c.depth_min_m), w.F64(c.depth_max_m);
  Put(w, c.base_from_camera);
}
void Get(ByteReader& r, Camera* c) {
  c->name = r.Str(), c->width = r.I32(), c->height = r.I32();
  c->fx = r.F64(), c->fy = r.F64(), c->cx = r.F64(), c->cy = r.F64();
  c->depth_min_m = r.F64(), c->depth_max_m = r.F64();
  Get(r, &c->base_from_camera);
}

void Put(ByteWriter& w, const Rig& rig) {
  w.U64(rig.cameras.size());
  for (const Camera& c : rig.cameras) Put(w, c);
  w.F64(rig.depth_png_scale);
}
void Get(ByteReader& r, Rig* rig) {
  rig->cameras.resize(r.Count(8));
  for (Camera& c : rig->cameras) Get(r, &c);
  rig->depth_png_scale = r.F64();
}

void Put(ByteWriter& w, const InstanceTable& t) {
  w.U64(t.instances.size());
  for (const auto& [id, info] : t.instances) {
    w.I32(id), w.I32(info.id), w.Str(info.category), w.Bool(info.movable);
    w.U8(info.color_bgr[0]), w.U8(info.color_bgr[1]), w.U8(info.color_bgr[2]);
    w.Str(info.status);
  }
}
void Get(ByteReader& r, InstanceTable* t) {
  const uint64_t n = r.Count(8);
  for (uint64_t k = 0; k < n && r.ok(); ++k) {
    const int32_t id = r.I32();
    InstanceInfo& info = t->instances[id];
    info.id = r.I32(), info.category = r.Str(), info.movable = r.Bool();
    info.color_bgr[0] = r.U8(), info.color_bgr[1] = r.U8();
    info.color_bgr[2] = r.U8();
    info.status = r.Str();
  }
}

// Any 2-D matrix: size, type, then the pixels row by row.
void Put(ByteWriter& w, const cv::Mat& m) {
  w.I32(m.rows), w.I32(m.cols), w.I32(m.type());
  const size_t row_bytes = m.cols * m.elemSize();
  for (int y = 0; y < m.rows; ++y) w.Raw(m.ptr(y), row_bytes);
}
void Get(ByteReader& r, cv::Mat* m) {
  const int rows = r.I32(), cols = r.I32(), type = r.I32();
  if (!r.ok() || rows < 0 || cols < 0 || type < 0 ||
      type >= CV_MAKETYPE(CV_DEPTH_MAX, CV_CN_MAX)) {
    return r.Fail();
  }
  const size_t elem = CV_ELEM_SIZE(type);
  if (rows > 0 && cols > 0 &&
      static_cast<uint64_t>(rows) * cols * elem > r.Remaining()) {
    return r.Fail();
  }
  m->create(rows, cols, type);
  for (int y = 0; y < rows; ++y) r.Raw(m->ptr(y), cols * elem);
}

void Put(ByteWriter& w, const ImageKey& k) { w.I64(k.tick), w.I32(k.camera); }
void Get(ByteReader& r, ImageKey* k) { k->tick = r.I64(), k->camera = r.I32(); }

void Put(ByteWriter& w, const std::vector<std::string>& v) {
  w.U64(v.size());
  for (const std::string& s : v) w.Str(s);
}
void Get(ByteReader& r, std::vector<std::string>* v) {
  v->resize(r.Count(8));
  for (std::string& s : *v) s = r.Str();
}

void Put(ByteWriter& w, const LabelMeDocument& d) {
  w.Str(d.version), w.Str(d.image_path);
  w.I32(d.image_width), w.I32(d.image_height);
  w.U64(d.shapes.size());
  for (const LabelMeShape& s : d.shapes) {
    w.Str(s.label);
    w.U64(s.points.size());
    for (const cv::Point2d& p : s.points) w.F64(p.x), w.F64(p.y);
    w.I32(s.group_id), w.Str(s.shape_type);
  }
}
void Get(ByteReader& r, LabelMeDocument* d) {
  d->version = r.Str(), d->image_path = r.Str();
  d->image_width = r.I32(), d->image_height = r.I32();
  d->shapes.resize(r.Count(8));
  for (LabelMeShape& s : d->shapes) {
    s.label = r.Str();
    s.points.resize(r.Count(16));
    for (cv::Point2d& p : s.points) p.x = r.F64(), p.y = r.F64();
    s.group_id = r.I32(), s.shape_type = r.Str();
  }
}

template <typename T>
void Codec(TypeInfo* info, void (*put)(ByteWriter&, const T&),
           void (*get)(ByteReader&, T*)) {
  SetCodec<T>(
      info, [put](const T& v, ByteWriter& w) { put(w, v); },
      [get](ByteReader& r, T* v) {
        get(r, v);
        return r.ok();
      });
}

void PutPose2d(ByteWriter& w, const Pose2d& p) {
  w.F64(p.x_m), w.F64(p.y_m), w.F64(p.yaw_rad);
}
void GetPose2d(ByteReader& r, Pose2d* p) {
  p->x_m = r.F64(), p->y_m = r.F64(), p->yaw_rad = r.F64();
}

void PutTrajectory(ByteWriter& w, const Trajectory& t) {
  w.U64(t.entries.size());
  for (const Trajectory::Entry& e : t.entries) {
    w.F64(e.timestamp_s);
    Put(w, e.pose);
  }
}
void GetTrajectory(ByteReader& r, Trajectory* t) {
  t->entries.resize(r.Count(64));
  for (Trajectory::Entry& e : t->entries) {
    e.timestamp_s = r.F64();
    Get(r, &e.pose);
  }
}

void PutLabelMap(ByteWriter& w, const LabelMap& m) { Put(w, m.ids); }
void GetLabelMap(ByteReader& r, LabelMap* m) { Get(r, &m->ids); }

void PutSelection(ByteWriter& w, const ImageSelection& s) {
  w.U64(s.images.size());
  for (const ImageKey& k : s.images) Put(w, k);
  w.U64(s.covered_after.size());
  for (int64_t c : s.covered_after) w.I64(c);
  w.I64(s.total_surface_voxels);
}
void GetSelection(ByteReader& r, ImageSelection* s) {
  s->images.resize(r.Count(12));
  for (ImageKey& k : s->images) Get(r, &k);
  s->covered_after.resize(r.Count(8));
  for (int64_t& c : s->covered_after) c = r.I64();
  s->total_surface_voxels = r.I64();
}

void PutArtifacts(ByteWriter& w, const ArtifactList& list) {
  w.U64(list.items.size());
  for (const Artifact& a : list.items) {
    w.Str(a.kind);
    w.Str(a.path);
    w.Bool(a.is_dir);
    w.Str(a.what);
    w.Str(a.made_by);
    w.I64(a.count);
  }
}
void GetArtifacts(ByteReader& r, ArtifactList* list) {
  // Each record holds at least five lengths, a flag and a count.
  list->items.resize(r.Count(49));
  for (Artifact& a : list->items) {
    a.kind = r.Str();
    a.path = r.Str();
    a.is_dir = r.Bool();
    a.what = r.Str();
    a.made_by = r.Str();
    a.count = r.I64();
  }
}

void PutLabelMapSet(ByteWriter& w, const LabelMapSet& s) {
  Put(w, s.camera_names);
  w.U64(s.ids.size());
  for (const auto& [key, ids] : s.ids) {
    Put(w, key);
    Put(w, ids);
  }
  Put(w, s.instances);
}
void GetLabelMapSet(ByteReader& r, LabelMapSet* s) {
  Get(r, &s->camera_names);
  const uint64_t n = r.Count(24);
  for (uint64_t k = 0; k < n && r.ok(); ++k) {
    ImageKey key;
    Get(r, &key);
    Get(r, &s->ids[key]);
  }
  Get(r, &s->instances);
}

void PutAssociation(ByteWriter& w, const InstanceAssociation& a) {
  Put(w, a.camera_names);
  w.U64(a.local_to_global.size());
  for (const auto& [key, map] : a.local_to_global) {
    Put(w, key);
    w.U64(map.size());
    for (const auto& [local, global] : map) w.I32(local), w.I32(global);
  }
  Put(w, a.instances);
  w.I64(a.accepted_pairs), w.I64(a.image_pairs);
}
void GetAssociation(ByteReader& r, InstanceAssociation* a) {
  Get(r, &a->camera_names);
  const uint64_t n = r.Count(20);
  for (uint64_t k = 0; k < n && r.ok(); ++k) {
    ImageKey key;
    Get(r, &key);
    std::map<int32_t, int32_t>& map = a->local_to_global[key];
    const uint64_t m = r.Count(8);
    for (uint64_t j = 0; j < m && r.ok(); ++j) {
      const int32_t local = r.I32();
      map[local] = r.I32();
    }
  }
  Get(r, &a->instances);
  a->accepted_pairs = r.I64(), a->image_pairs = r.I64();
}

void PutAnnotations(ByteWriter& w, const AnnotationSet& s) {
  Put(w, s.camera_names);
  w.U64(s.images.size());
  for (const auto& [key, doc] : s.images) {
    Put(w, key);
    Put(w, doc);
  }
  Put(w, s.categories);
}
void GetAnnotations(ByteReader& r, AnnotationSet* s) {
  Get(r, &s->camera_names);
  const uint64_t n = r.Count(12);
  for (uint64_t k = 0; k < n && r.ok(); ++k) {
    ImageKey key;
    Get(r, &key);
    Get(r, &s->images[key]);
  }
  Get(r, &s->categories);
}

template <typename T>
void PutT(ByteWriter& w, const T& v) {
  Put(w, v);
}
template <typename T>
void GetT(ByteReader& r, T* v) {
  Get(r, v);
}

}  // namespace

void SetVisionTypeCodec(TypeInfo* info) {
  const std::string& key = info->key;
  if (key == TypeKey<Rigid3d>()) {
    Codec<Rigid3d>(info, PutT<Rigid3d>, GetT<Rigid3d>);
  } else if (key == TypeKey<Pose2d>()) {
    Codec<Pose2d>(info, PutPose2d, GetPose2d);
  } else if (key == TypeKey<Camera>()) {
    Codec<Camera>(info, PutT<Camera>, GetT<Camera>);
  } else if (key == TypeKey<Rig>()) {
    Codec<Rig>(info, PutT<Rig>, GetT<Rig>);
  } else if (key == TypeKey<Trajectory>()) {
    Codec<Trajectory>(info, PutTrajectory, GetTrajectory);
  } else if (key == TypeKey<InstanceTable>()) {
    Codec<InstanceTable>(info, PutT<InstanceTable>, GetT<InstanceTable>);
  } else if (key == TypeKey<LabelMap>()) {
    Codec<LabelMap>(info, PutLabelMap, GetLabelMap);
  } else if (key == TypeKey<ImageSelection>()) {
    Codec<ImageSelection>(info, PutSelection, GetSelection);
  } else if (key == TypeKey<LabelMapSet>()) {
    Codec<LabelMapSet>(info, PutLabelMapSet, GetLabelMapSet);
  } else if (key == TypeKey<InstanceAssociation>()) {
    Codec<InstanceAssociation>(info, PutAssociation, GetAssociation);
  } else if (key == TypeKey<AnnotationSet>()) {
    Codec<AnnotationSet>(info, PutAnnotations, GetAnnotations);
  } else if (key == TypeKey<ArtifactList>()) {
    Codec<ArtifactList>(info, PutArtifacts, GetArtifacts);
  }
}

}  // namespace rir
