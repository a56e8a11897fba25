// The byte codecs of the vision and annotation types: a decoded value is
// the encoded one bit for bit (poses that are not quite unit quaternions
// stay as they are, doubles with 17 digits survive), and damaged bytes are
// refused.

#include "engine/vision/io/vision_types_codec.h"

#include <gtest/gtest.h>

#include <cstring>

#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/types.h"

namespace rir {
namespace {

TypeRegistry& Registry() {
  static TypeRegistry* registry = [] {
    auto* r = new TypeRegistry();
    EXPECT_TRUE(RegisterVisionTypes(*r).ok());
    EXPECT_TRUE(RegisterAnnotationTypes(*r).ok());
    return r;
  }();
  return *registry;
}

template <typename T>
T RoundTrip(const T& value, std::string* bytes_out = nullptr) {
  StatusOr<std::string> bytes = Registry().Encode(Packet::Make<T>(value));
  EXPECT_TRUE(bytes.ok()) << bytes.status();
  StatusOr<Packet> back = Registry().Decode(TypeKey<T>(), *bytes);
  EXPECT_TRUE(back.ok()) << back.status();
  // Encoding the decoded value gives the same bytes: nothing was lost.
  StatusOr<std::string> again = Registry().Encode(*back);
  EXPECT_TRUE(again.ok());
  EXPECT_EQ(*again, *bytes);
  if (bytes_out != nullptr) *bytes_out = *bytes;
  return **back->Get<T>();
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, 8) == 0; }

Rigid3d OddPose() {
  Rigid3d pose;
  // Not normalised on purpose: the decoder must not renormalise.
  pose.rotation = Eigen::Quaterniond(0.7000000000000001, 0.1, -0.2, 0.3);
  pose.translation = Eigen::Vector3d(1.0 / 3.0, -2e-300, 12345.678901234567);
  return pose;
}

TEST(VisionTypesCodec, TrajectoryAndRigAreBitIdentical) {
  Trajectory t;
  t.entries.push_back({0.1, OddPose()});
  t.entries.push_back({1.0 / 7.0, Rigid3d()});
  const Trajectory back = RoundTrip(t);
  ASSERT_EQ(back.entries.size(), 2u);
  EXPECT_TRUE(SameBits(back.entries[1].timestamp_s, 1.0 / 7.0));
  EXPECT_TRUE(SameBits(back.entries[0].pose.rotation.w(), 0.7000000000000001));
  EXPECT_TRUE(SameBits(back.entries[0].pose.translation.y(), -2e-300));

  Rig rig;
  rig.cameras.resize(2);
  rig.cameras[1].name = "cam1";
  rig.cameras[1].fx = 570.30000000000007;
  rig.cameras[1].base_from_camera = OddPose();
  rig.depth_png_scale = 5000;
  const Rig rig_back = RoundTrip(rig);
  ASSERT_EQ(rig_back.cameras.size(), 2u);
  EXPECT_EQ(rig_back.cameras[1].name, "cam1");
  EXPECT_TRUE(SameBits(rig_back.cameras[1].fx, 570.30000000000007));
  EXPECT_EQ(rig_back.depth_png_scale, 5000);
}

TEST(VisionTypesCodec, AnnotationTypesRoundTrip) {
  LabelMapSet set;
  set.camera_names = {"cam0", "cam1"};
  cv::Mat ids(3, 4, CV_32SC1, cv::Scalar(7));
  ids.at<int32_t>(2, 3) = -5;
  set.ids[{12, 1}] = ids;
  set.instances.instances[7] = {7, "mug", true, {1, 2, 3}, "moved"};
  const LabelMapSet set_back = RoundTrip(set);
  ASSERT_EQ(set_back.ids.count({12, 1}), 1u);
  const cv::Mat& m = set_back.ids.at({12, 1});
  EXPECT_EQ(m.type(), CV_32SC1);
  EXPECT_EQ(cv::countNonZero(m != ids), 0);
  EXPECT_EQ(set_back.instances.instances.at(7).status, "moved");

  InstanceAssociation a;
  a.camera_names = {"cam0"};
  a.local_to_global[{3, 0}] = {{1, 4}, {2, 9}};
  a.accepted_pairs = 11;
  const InstanceAssociation a_back = RoundTrip(a);
  EXPECT_EQ(a_back.local_to_global.at({3, 0}).at(2), 9);
  EXPECT_EQ(a_back.accepted_pairs, 11);

  AnnotationSet notes;
  notes.camera_names = {"cam0"};
  LabelMeDocument doc;
  doc.image_path = "000003.png";
  doc.shapes.push_back({"mug", {{1.25, 2.5}, {0.1, 0.2}}, 3, "polygon"});
  notes.images[{3, 0}] = doc;
  notes.categories = {"mug", "table"};
  const AnnotationSet notes_back = RoundTrip(notes);
  const LabelMeShape& shape = notes_back.images.at({3, 0}).shapes.at(0);
  EXPECT_TRUE(SameBits(shape.points[1].x, 0.1));
  EXPECT_EQ(shape.group_id, 3);
  EXPECT_EQ(notes_back.categories.size(), 2u);

  ImageSelection sel;
  sel.images = {{5, 0}, {2, 1}};
  sel.covered_after = {10, 14};
  sel.total_surface_voxels = 20;
  const ImageSelection sel_back = RoundTrip(sel);
  EXPECT_EQ(sel_back.images[1].camera, 1);
  EXPECT_EQ(sel_back.covered_after[1], 14);
}

// A reused writer's records (SelectViews' top view) name the same files.
TEST(VisionTypesCodec, ArtifactRecordsRoundTrip) {
  ArtifactList list;
  list.items.push_back({"top_view", "/tmp/place/top_view.png", false,
                        "the selected views from above",
                        "annotation/SelectViews", 12});
  list.items.push_back({"labels", "labels", true, "", "", -1});
  const ArtifactList back = RoundTrip(list);
  ASSERT_EQ(back.items.size(), 2u);
  EXPECT_EQ(back.items[0].path, "/tmp/place/top_view.png");
  EXPECT_EQ(back.items[0].made_by, "annotation/SelectViews");
  EXPECT_EQ(back.items[0].count, 12);
  EXPECT_FALSE(back.items[0].is_dir);
  EXPECT_TRUE(back.items[1].is_dir);
  EXPECT_EQ(back.items[1].count, -1);
}

TEST(VisionTypesCodec, DamagedBytesAreRefused) {
  LabelMapSet set;
  set.camera_names = {"cam0"};
  set.ids[{0, 0}] = cv::Mat(2, 2, CV_32SC1, cv::Scalar(1));
  std::string bytes;
  RoundTrip(set, &bytes);
  for (size_t cut : {size_t{1}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_FALSE(
        Registry().Decode(TypeKey<LabelMapSet>(), bytes.substr(0, cut)).ok())
        << cut;
  }
  EXPECT_FALSE(Registry().Decode(TypeKey<LabelMapSet>(), bytes + "?").ok());
}

}  // namespace
}  // namespace rir
