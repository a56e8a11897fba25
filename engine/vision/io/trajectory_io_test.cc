#include "engine/vision/io/trajectory_io.h"

#include <gtest/gtest.h>

#include "engine/vision/io/io_test_util.h"

namespace rir {
namespace {
using testing::Contains;
using testing::TempDir;

TEST(TumTrajectory, RoundTripKeepsPosesAndTimestamps) {
  Trajectory t;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(1, 2, 3).normalized()));
    t.entries.push_back(
        {1305031102.175304 + 0.033 * i,
         Rigid3d(q, Eigen::Vector3d(0.1 * i, -0.2 * i, 1.5 + 0.01 * i))});
  }
  TempDir dir;
  ASSERT_TRUE(WriteTumTrajectory(t, dir / "traj.txt", "test").ok());
  StatusOr<Trajectory> back = ReadTumTrajectory(dir / "traj.txt");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->entries.size(), t.entries.size());
  for (size_t i = 0; i < t.entries.size(); ++i) {
    EXPECT_NEAR(back->entries[i].timestamp_s, t.entries[i].timestamp_s, 1e-6);
    EXPECT_LT(
        (back->entries[i].pose.translation - t.entries[i].pose.translation)
            .norm(),
        1e-8);
    EXPECT_LT(RotationDistanceDeg(back->entries[i].pose, t.entries[i].pose),
              1e-6);
  }
}

// The fuzzer's find: a stamp the parser accepts but whose %f text is longer
// than a fixed line buffer (1.3e220 s: 228 digits) must still read back.
TEST(TumTrajectory, HugeValuesReadBack) {
  const std::string text =
      "1305031102.211214 1.3416 0.6258 1.6595 0.659 0.6107 -0.2939 -0.32\n"
      "1305031102.24e211 1.3421 0.6245 11100000 0.6598 0.6101 -0.2932 "
      "-0.3281\n";
  StatusOr<Trajectory> t = ParseTumTrajectory(text, "t.txt");
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_EQ(t->entries.size(), 2u);
  StatusOr<Trajectory> again =
      ParseTumTrajectory(FormatTumTrajectory(*t), "again.txt");
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->entries.size(), 2u);
  EXPECT_EQ(again->entries[1].timestamp_s, t->entries[1].timestamp_s);
  EXPECT_NEAR(again->entries[1].pose.translation.z(), 11100000.0, 1e-6);
}

TEST(TumTrajectory, CommentsAndBlankLinesAreSkipped) {
  StatusOr<Trajectory> t = ParseTumTrajectory(
      "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n\n"
      "1.0 1 2 3 0 0 0 1\n  \n2.5 4 5 6 0 0 0.7071068 0.7071068\n",
      "gt.txt");
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_EQ(t->entries.size(), 2u);
  EXPECT_DOUBLE_EQ(t->entries[1].timestamp_s, 2.5);
  EXPECT_NEAR(t->entries[1].pose.rotation.z(), 0.7071068, 1e-6);
}

TEST(TumTrajectory, BadLinesNameFileAndLine) {
  StatusOr<Trajectory> t =
      ParseTumTrajectory("# c\n1.0 1 2 3 0 0 0 1\n2.0 1 2 3 0 0 1\n", "gt.txt");
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(Contains(t.status().ToString(), "gt.txt:3:")) << t.status();
  EXPECT_TRUE(Contains(t.status().ToString(), "8 columns")) << t.status();

  t = ParseTumTrajectory(
      "1.0 1 2 3 0 0 0 1\n2.0 1 2 3 0 0 0 1\n"
      "1.5 1 2 3 0 0 0 1\n",
      "gt.txt");
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(Contains(t.status().ToString(), "gt.txt:3:")) << t.status();
  EXPECT_TRUE(Contains(t.status().ToString(), "increase")) << t.status();

  t = ParseTumTrajectory("1.0 1 2 x 0 0 0 1\n", "gt.txt");
  EXPECT_TRUE(Contains(t.status().ToString(), "'x' is not a number"));
  t = ParseTumTrajectory("1.0 1 2 3 0 0 0 3\n", "gt.txt");
  EXPECT_TRUE(Contains(t.status().ToString(), "quaternion"));
}

// The header's ids are integers: a fraction or a number beyond int64 was
// converted silently (undefined behaviour for the latter; found by
// fuzz/trajectory_fuzz.cc).
TEST(Open3dLog, HeaderOfNonIntegersNamesTheLine) {
  const std::string matrix = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  EXPECT_TRUE(ParseOpen3dLog("0 0 1\n" + matrix, "t.log").ok());
  for (const char* header : {"0 0 3e97", "0 0.5 1", "nan 0 1"}) {
    auto log =
        ParseOpen3dLog("0 0 1\n" + matrix + header + "\n" + matrix, "t.log");
    ASSERT_FALSE(log.ok()) << header;
    EXPECT_TRUE(Contains(log.status().ToString(),
                         "t.log:6: expected a header \"id id n\" of three "
                         "integers"))
        << log.status();
  }
}

TEST(PoseMatrixFile, ThreeRowsIsAClearError) {
  TempDir dir;
  testing::WriteText(dir / "frame-000000.pose.txt",
                     "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  StatusOr<Rigid3d> p = ReadPoseMatrixFile(dir / "frame-000000.pose.txt");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(Contains(p.status().ToString(), "frame-000000.pose.txt"));
  EXPECT_TRUE(Contains(p.status().ToString(),
                       "expected 4 rows of 4 numbers, found 3 rows"))
      << p.status();
  testing::WriteText(dir / "r.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_TRUE(Contains(ReadPoseMatrixFile(dir / "r.txt").status().ToString(),
                       "not a rotation"));
  testing::WriteText(dir / "ok.txt", "0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n");
  StatusOr<Rigid3d> ok = ReadPoseMatrixFile(dir / "ok.txt");
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_LT((*ok * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 3)).norm(),
            1e-12);
}

TEST(Open3dLog, ReadsRealTrajectory) {
  const std::string path = testing::DataDir() +
                           "/icl-nuim-livingroom1-open3d/"
                           "open3d_reconstructed_trajectory.log";
  if (testing::DataDir().empty() || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << path;
  }
  StatusOr<std::vector<Open3dLogEntry>> log = ReadOpen3dLog(path);
  ASSERT_TRUE(log.ok()) << log.status();
  ASSERT_EQ(log->size(), 211u);  // 1055 lines / 5
  EXPECT_EQ((*log)[1].id0, 1);
  EXPECT_EQ((*log)[1].count, 2);
  EXPECT_NEAR((*log)[1].pose.translation.y(), -0.02351636, 1e-8);
  TempDir dir;
  testing::WriteText(dir / "bad.log", "0 0 1\n1 0 0 0\n0 1 0 0\n");
  EXPECT_FALSE(ReadOpen3dLog(dir / "bad.log").ok());
}

}  // namespace
}  // namespace rir
