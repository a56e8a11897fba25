#include "engine/vision/io/rig_io.h"

#include <gtest/gtest.h>

#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/io_test_util.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {
using testing::Contains;
using testing::TempDir;

Rig FourCameraRig() {
  Rig rig;
  rig.depth_png_scale = 1000;
  for (int i = 0; i < 4; ++i) {
    Camera c;
    c.name = "cam" + std::to_string(i);
    c.fx = 570.3 + i * 0.123456789;
    c.fy = 570.3;
    c.cx = 319.5;
    c.cy = 239.5 + i;
    c.depth_min_m = 0.5;
    c.depth_max_m = 4.5;
    // Optical frames looking out at yaw 0, 90, 180, 270 degrees.
    const Eigen::Matrix3d base_from_optical =
        (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
    const Eigen::Quaterniond yaw(
        Eigen::AngleAxisd(i * M_PI / 2, Eigen::Vector3d::UnitZ()));
    c.base_from_camera =
        Rigid3d(yaw * Eigen::Quaterniond(base_from_optical),
                Eigen::Vector3d(0.1 * std::cos(i * M_PI / 2),
                                0.1 * std::sin(i * M_PI / 2), 1.4));
    rig.cameras.push_back(c);
  }
  return rig;
}

TEST(RigYaml, RoundTripIsExact) {
  const Rig rig = FourCameraRig();
  TempDir dir;
  ASSERT_TRUE(WriteRigYaml(rig, dir / "rig.yaml").ok());
  StatusOr<Rig> back = ReadRigYaml(dir / "rig.yaml");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->cameras.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const Camera& a = rig.cameras[i];
    const Camera& b = back->cameras[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.fx, b.fx);
    EXPECT_EQ(a.cy, b.cy);
    EXPECT_EQ(a.depth_max_m, b.depth_max_m);
    EXPECT_LT((a.base_from_camera.translation - b.base_from_camera.translation)
                  .norm(),
              1e-15);
    EXPECT_LT(RotationDistanceDeg(a.base_from_camera, b.base_from_camera),
              1e-6);
  }
}

TEST(RigYaml, DesignDocumentExampleParses) {
  StatusOr<Rig> rig = ParseRigYaml(R"(
depth_png_scale: 1000          # PNG units per metre
cameras:
  - name: cam0                 # also the folder name
    width: 640
    height: 480
    fx: 570.3
    fy: 570.3
    cx: 319.5
    cy: 239.5
    depth_min_m: 0.5
    depth_max_m: 4.5
    base_from_camera:          # x_base = R * x_camera + t
      translation_m: [0.0, 0.0, 1.4]
      quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]
)",
                                   "rig.yaml");
  ASSERT_TRUE(rig.ok()) << rig.status();
  // The optical z axis (forward) is the base x axis (forward).
  const Eigen::Vector3d forward =
      rig->cameras[0].base_from_camera.rotation * Eigen::Vector3d::UnitZ();
  EXPECT_LT((forward - Eigen::Vector3d::UnitX()).norm(), 1e-12);
}

TEST(RigYaml, BadFieldsNameFileLineAndField) {
  const std::string good_camera =
      "  - name: cam0\n    width: 640\n    height: 480\n    fx: 570\n"
      "    fy: 570\n    cx: 320\n    cy: 240\n    depth_min_m: 0.5\n"
      "    depth_max_m: 4.5\n    base_from_camera:\n"
      "      translation_m: [0, 0, 1]\n      quaternion_xyzw: [0, 0, 0, 1]\n";
  std::string text =
      "depth_png_scale: 1000\ncameras:\n" + good_camera + good_camera;
  StatusOr<Rig> rig = ParseRigYaml(text, "rig.yaml");
  ASSERT_FALSE(rig.ok());
  EXPECT_TRUE(Contains(rig.status().ToString(), "duplicate camera name"));

  std::string bad = good_camera;
  bad.replace(bad.find("fx: 570"), 7, "fx: abc");
  rig = ParseRigYaml("depth_png_scale: 1000\ncameras:\n" + bad, "rig.yaml");
  ASSERT_FALSE(rig.ok());
  EXPECT_TRUE(Contains(rig.status().ToString(), "rig.yaml:3: cameras[0].fx"))
      << rig.status();
  bad = good_camera;
  bad.replace(bad.find("[0, 0, 0, 1]"), 12, "[0, 0, 0, 2]");
  rig = ParseRigYaml("depth_png_scale: 1000\ncameras:\n" + bad, "rig.yaml");
  EXPECT_TRUE(Contains(rig.status().ToString(), "quaternion_xyzw has norm"));
  rig = ParseRigYaml("depth_png_scale: 1000\ncameras: [\n", "rig.yaml");
  EXPECT_TRUE(Contains(rig.status().ToString(), "not valid YAML"));
  EXPECT_EQ(ReadRigYaml("/nonexistent/rig.yaml").status().code(),
            StatusCode::kNotFound);
}

// A size beyond int is refused before the conversion (undefined
// behaviour; found by fuzz/rig_fuzz.cc).
TEST(RigYaml, HugeImageSizeIsRefusedWithTheLine) {
  const std::string text =
      "depth_png_scale: 1000\ncameras:\n  - {name: cam0, width: 6.4e44, "
      "height: 480, fx: 570, fy: 570, cx: 320, cy: 240, depth_min_m: 0.5, "
      "depth_max_m: 4.5, base_from_camera: {translation_m: [0, 0, 1], "
      "quaternion_xyzw: [0, 0, 0, 1]}}\n";
  StatusOr<Rig> rig = ParseRigYaml(text, "rig.yaml");
  ASSERT_FALSE(rig.ok());
  EXPECT_TRUE(Contains(rig.status().ToString(),
                       "rig.yaml:3: cameras[0]: width and height must be in "
                       "1..100000 px, got 6.4e+44x480"))
      << rig.status();
}

TEST(RigYaml, DeepNestingNamesTheFileAndTheLimit) {
  const std::string deep =
      "depth_png_scale: 1000\ncameras: " + std::string(2000, '[') +
      std::string(2000, ']') + "\n";
  StatusOr<Rig> rig = ParseRigYaml(deep, "rig.yaml");
  ASSERT_FALSE(rig.ok());
  const std::string text = rig.status().ToString();
  EXPECT_TRUE(Contains(text, "rig.yaml:")) << text;
  EXPECT_TRUE(Contains(text, "nesting level 500")) << text;
  EXPECT_FALSE(Contains(text, "bad file")) << text;
}

TEST(CameraYaml, RoundTrip) {
  TempDir dir;
  const Camera cam = FourCameraRig().cameras[3];
  ASSERT_TRUE(WriteCameraYaml(cam, dir / "cam.yaml").ok());
  StatusOr<Camera> back = ReadCameraYaml(dir / "cam.yaml");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->name, "cam3");
  EXPECT_EQ(back->fx, cam.fx);
}

TEST(InstanceTableYaml, RoundTripAndErrors) {
  InstanceTable table;
  table.instances[1] = {1, "chair", true, {10, 20, 30}, "moved"};
  table.instances[7] = {7, "wall", false, DefaultInstanceColor(7), ""};
  TempDir dir;
  ASSERT_TRUE(WriteInstanceTable(table, dir / "instances.yaml").ok());
  StatusOr<InstanceTable> back = ReadInstanceTable(dir / "instances.yaml");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->instances.size(), 2u);
  EXPECT_EQ(back->Find(1)->category, "chair");
  EXPECT_EQ(back->Find(1)->status, "moved");
  EXPECT_EQ(back->Find(1)->color_bgr, cv::Vec3b(10, 20, 30));
  EXPECT_FALSE(back->Find(7)->movable);
  EXPECT_EQ(back->Find(7)->color_bgr, DefaultInstanceColor(7));

  StatusOr<InstanceTable> bad = ParseInstanceTable(
      "instances:\n  - id: 1\n    category: a\n  - id: 1\n    category: b\n",
      "instances.yaml");
  EXPECT_TRUE(Contains(bad.status().ToString(), "duplicate id 1"));
  bad = ParseInstanceTable(
      "instances:\n  - id: 2\n    category: a\n    status: lost\n", "i.yaml");
  EXPECT_TRUE(Contains(bad.status().ToString(), "i.yaml:2: instances[0]"))
      << bad.status();
  bad = ParseInstanceTable("instances:\n  - id: 0\n    category: a\n", "i");
  EXPECT_TRUE(Contains(bad.status().ToString(), "1..65535"));
  EXPECT_NE(DefaultInstanceColor(1), DefaultInstanceColor(2));
}

}  // namespace
}  // namespace rir
