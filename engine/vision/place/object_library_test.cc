// Object library: agglomerative merging by RANSAC (not by the SfM poses),
// twins, the descriptor index, and the files (round trip, corrupt files).

#include "engine/vision/place/object_library.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace rir {
namespace {

// A synthetic object: points on a 20 x 15 x 10 cm box surface (world),
// each with its own random SIFT-like descriptor (0..255 per element).
struct SyntheticObject {
  std::vector<Eigen::Vector3d> points_world;
  cv::Mat descriptors;  // CV_32F
};

SyntheticObject MakeObject(uint64_t seed, const Eigen::Vector3d& centre,
                           int n = 300) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> face(0, 5);
  const Eigen::Vector3d half(0.10, 0.075, 0.05);
  SyntheticObject o;
  o.descriptors.create(n, 128, CV_32F);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d p(u(rng) * half.x(), u(rng) * half.y(), u(rng) * half.z());
    const int f = face(rng);
    p[f / 2] = (f % 2 ? 1 : -1) * half[f / 2];
    o.points_world.push_back(centre + p);
    for (int j = 0; j < 128; ++j) {
      o.descriptors.at<float>(i, j) = std::floor((u(rng) + 1.0) * 127.5);
    }
  }
  return o;
}

// A camera 0.8 m from `centre`, looking at it, at azimuth `azimuth_rad`.
Rigid3d LookAt(const Eigen::Vector3d& centre, double azimuth_rad) {
  const Eigen::Vector3d eye =
      centre + Eigen::Vector3d(0.8 * std::cos(azimuth_rad),
                               0.8 * std::sin(azimuth_rad), 0.3);
  const Eigen::Vector3d z = (centre - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return Rigid3d(Eigen::Quaterniond(R), eye);
}

// The points of `o` a camera at `world_from_camera` sees: those on faces
// turned towards it, with 1 mm noise and descriptor noise of +-2 levels.
ObjectPointSet View(const SyntheticObject& o, const Eigen::Vector3d& centre,
                    const Rigid3d& world_from_camera, int64_t tick,
                    uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::uniform_real_distribution<double> dn(-2.0, 2.0);
  ObjectPointSet s;
  s.key = {tick, 0};
  s.world_from_camera = world_from_camera;
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  const Eigen::Vector3d eye = world_from_camera.translation;
  const Eigen::Vector3d half(0.10, 0.075, 0.05);
  std::vector<int> rows;
  for (int i = 0; i < static_cast<int>(o.points_world.size()); ++i) {
    const Eigen::Vector3d p = o.points_world[i] - centre;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) {
      if (std::abs(std::abs(p[a]) - half[a]) < 1e-9) normal[a] = p[a] > 0 ? 1 : -1;
    }
    if (normal.dot(eye - o.points_world[i]) <= 0) continue;
    rows.push_back(i);
  }
  s.features.descriptors.create(static_cast<int>(rows.size()), 128, CV_32F);
  for (size_t k = 0; k < rows.size(); ++k) {
    const Eigen::Vector3d pc = camera_from_world * o.points_world[rows[k]];
    s.features.points_camera.push_back(
        pc + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    s.features.keypoints.emplace_back(static_cast<float>(rows[k]), 0.f, 1.f);
    for (int j = 0; j < 128; ++j) {
      s.features.descriptors.at<float>(static_cast<int>(k), j) =
          std::clamp(o.descriptors.at<float>(rows[k], j) +
                         static_cast<float>(std::round(dn(rng))),
                     0.f, 255.f);
    }
  }
  return s;
}

TEST(ObjectClustersTest, MergesEightViewsByRansacNotByThePoses) {
  const Eigen::Vector3d centre(1.0, 2.0, 0.8);
  const SyntheticObject object = MakeObject(7, centre);
  std::vector<ObjectPointSet> sets;
  std::vector<Rigid3d> truth;
  for (int v = 0; v < 8; ++v) {
    // Views 45 degrees apart: neighbours share two faces.
    const Rigid3d pose = LookAt(centre, v * M_PI / 4.0 + 0.3);
    truth.push_back(pose);
    ObjectPointSet s = View(object, centre, pose, v, 100 + v);
    if (v == 3) s.world_from_camera.translation += Eigen::Vector3d(0.05, 0, 0);
    sets.push_back(std::move(s));
  }
  ClusteringStats stats;
  StatusOr<std::vector<ObjectCluster>> clusters =
      MergeIntoClusters(sets, ClusterOptions{}, &stats);
  ASSERT_TRUE(clusters.ok()) << clusters.status().ToString();
  ASSERT_EQ(clusters->size(), 1u);
  const ObjectCluster& c = clusters->front();
  EXPECT_EQ(c.members.size(), 8u);
  EXPECT_EQ(stats.merges, 7);
  // The cluster's geometry is exact: through the TRUE pose of its reference
  // image every point lies on the object point it was seen as.
  int64_t ref = c.members[0].key.tick;
  const Rigid3d world_from_cluster_true = truth[ref];
  double sum2 = 0;
  for (int i = 0; i < c.num_points(); ++i) {
    const int id = static_cast<int>(c.observations[i][0].u_px);
    for (const PointObservation& o : c.observations[i]) {
      ASSERT_EQ(static_cast<int>(o.u_px), id) << "two object points fused";
    }
    const Eigen::Vector3d w = world_from_cluster_true * c.points[i].cast<double>();
    sum2 += (w - object.points_world[id]).squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum2 / c.num_points()), 0.002);
  // Members' poses come from RANSAC: view 3 (its SfM pose 5 cm off) sits
  // where it truly is.
  for (const ClusterMember& m : c.members) {
    const Rigid3d world_from_camera =
        world_from_cluster_true * m.cluster_from_camera;
    EXPECT_LT((world_from_camera.translation - truth[m.key.tick].translation)
                  .norm(),
              0.005)
        << "view " << m.key.tick;
  }
  // Fused duplicates: fewer points than keypoints in all, none seen once
  // by two images that both saw it.
  size_t keypoints = 0;
  for (const auto& s : sets) keypoints += s.features.points_camera.size();
  EXPECT_LT(static_cast<size_t>(c.num_points()), keypoints);
  EXPECT_LE(c.num_points(), 300);
}

TEST(ObjectClustersTest, DisjointSidesStaySeparateClusters) {
  const Eigen::Vector3d centre(0, 0, 0.5);
  const SyntheticObject object = MakeObject(8, centre);
  // Two views from opposite sides share no face except the top.
  std::vector<ObjectPointSet> sets;
  sets.push_back(View(object, centre, LookAt(centre, 0.0), 0, 1));
  sets.push_back(View(object, centre, LookAt(centre, M_PI), 1, 2));
  // Remove the shared top face points from the second view (z = max).
  ObjectPointSet& b = sets[1];
  ObjectPointSet kept = b;
  kept.features.points_camera.clear();
  kept.features.keypoints.clear();
  cv::Mat d;
  const Rigid3d wc = b.world_from_camera;
  for (size_t i = 0; i < b.features.points_camera.size(); ++i) {
    if ((wc * b.features.points_camera[i]).z() > centre.z() + 0.045) continue;
    kept.features.points_camera.push_back(b.features.points_camera[i]);
    kept.features.keypoints.push_back(b.features.keypoints[i]);
    d.push_back(b.features.descriptors.row(static_cast<int>(i)));
  }
  kept.features.descriptors = d;
  sets[1] = kept;
  StatusOr<std::vector<ObjectCluster>> clusters =
      MergeIntoClusters(sets, ClusterOptions{});
  ASSERT_TRUE(clusters.ok());
  EXPECT_EQ(clusters->size(), 2u);
}

ObjectLibrary TwoTwinsAndOther() {
  ObjectLibrary lib;
  lib.made_by = "test";
  const Eigen::Vector3d a(0, 0, 0.5), b(2.0, 0, 0.5), c(0, 2.0, 0.5);
  const SyntheticObject twin = MakeObject(11, a);
  SyntheticObject twin2 = MakeObject(11, b);  // same texture, elsewhere
  const SyntheticObject other = MakeObject(12, c);
  int id = 1;
  for (const auto& [obj, centre] :
       std::vector<std::pair<const SyntheticObject*, Eigen::Vector3d>>{
           {&twin, a}, {&twin2, b}, {&other, c}}) {
    std::vector<ObjectPointSet> sets;
    for (int v = 0; v < 2; ++v) {
      sets.push_back(
          View(*obj, centre, LookAt(centre, v * 0.5), v, 10 * id + v));
    }
    StatusOr<std::vector<ObjectCluster>> clusters =
        MergeIntoClusters(sets, ClusterOptions{});
    EXPECT_TRUE(clusters.ok());
    ObjectModel m;
    m.id = id++;
    m.category = "chair";
    m.clusters = *clusters;
    m.color_hist.assign(kColorBins, 1.f / kColorBins);
    m.normal_hist.assign(kNormalBins, 1.f / kNormalBins);
    m.box.size_m = Eigen::Vector3d(0.2, 0.15, 0.1);
    m.box.world_from_object.translation = centre;
    lib.objects.push_back(std::move(m));
  }
  return lib;
}

TEST(ObjectLibraryTest, TwinsStayApartAndLookAlike) {
  ObjectLibrary lib = TwoTwinsAndOther();
  ASSERT_TRUE(FindLookAlikes(ClusterOptions::Defaults(), &lib).ok());
  ASSERT_EQ(lib.objects.size(), 3u);
  EXPECT_EQ(lib.objects[0].look_alikes, std::vector<int32_t>{2});
  EXPECT_EQ(lib.objects[1].look_alikes, std::vector<int32_t>{1});
  EXPECT_TRUE(lib.objects[2].look_alikes.empty());
  // Each twin keeps its own clusters and training pose (testing decides by
  // position).
  EXPECT_GT((lib.objects[0].clusters[0].world_from_cluster.translation -
             lib.objects[1].clusters[0].world_from_cluster.translation)
                .norm(),
            1.5);
}

TEST(ObjectLibraryTest, IndexFindsEachPointItsOwnEntry) {
  ObjectLibrary lib = TwoTwinsAndOther();
  StatusOr<ObjectDescriptorIndex> index = ObjectDescriptorIndex::Build(lib);
  ASSERT_TRUE(index.ok()) << index.status().ToString();
  const ObjectCluster& c = lib.objects[2].clusters[0];
  StatusOr<std::vector<std::vector<ObjectDescriptorIndex::Match>>> m =
      index->Query(c.descriptors, 2);
  ASSERT_TRUE(m.ok());
  int exact = 0;
  for (int i = 0; i < c.num_points(); ++i) {
    ASSERT_FALSE((*m)[i].empty());
    const auto& e = (*m)[i][0].entry;
    exact += e.object == 2 && e.cluster == 0 && e.point == i &&
             (*m)[i][0].distance < 1e-3;
  }
  EXPECT_GE(exact, c.num_points() * 95 / 100);  // approximate search
}

class ObjectLibraryIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("object_library_io_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    lib_ = TwoTwinsAndOther();
    ASSERT_TRUE(FindLookAlikes(ClusterOptions::Defaults(), &lib_).ok());
    ASSERT_TRUE(SaveObjectLibrary(lib_, dir_.string()).ok());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Bin() const { return (dir_ / "clusters.bin").string(); }
  std::string Yaml() const { return (dir_ / "library.yaml").string(); }
  std::filesystem::path dir_;
  ObjectLibrary lib_;
};

TEST_F(ObjectLibraryIoTest, RoundTrip) {
  StatusOr<ObjectLibrary> back = LoadObjectLibrary(dir_.string());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->objects.size(), lib_.objects.size());
  EXPECT_EQ(back->made_by, "test");
  for (size_t o = 0; o < lib_.objects.size(); ++o) {
    const ObjectModel& a = lib_.objects[o];
    const ObjectModel& b = back->objects[o];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.category, b.category);
    EXPECT_EQ(a.look_alikes, b.look_alikes);
    EXPECT_EQ(a.color_hist, b.color_hist);
    EXPECT_LT((a.box.size_m - b.box.size_m).norm(), 1e-6);
    ASSERT_EQ(a.clusters.size(), b.clusters.size());
    for (size_t k = 0; k < a.clusters.size(); ++k) {
      const ObjectCluster& ca = a.clusters[k];
      const ObjectCluster& cb = b.clusters[k];
      ASSERT_EQ(ca.num_points(), cb.num_points());
      EXPECT_EQ(ca.points, cb.points);
      EXPECT_EQ(cv::norm(ca.descriptors, cb.descriptors, cv::NORM_INF), 0.0);
      EXPECT_LT((ca.world_from_cluster.translation -
                 cb.world_from_cluster.translation).norm(), 1e-8);
      ASSERT_EQ(ca.members.size(), cb.members.size());
      EXPECT_EQ(ca.members[1].key.tick, cb.members[1].key.tick);
    }
  }
  EXPECT_EQ(Summarize(*back).clusters, Summarize(lib_).clusters);
  EXPECT_EQ(Summarize(*back).look_alike_pairs, 1);
}

TEST_F(ObjectLibraryIoTest, TruncatedBinNamesTheFile) {
  std::filesystem::resize_file(Bin(), std::filesystem::file_size(Bin()) - 100);
  StatusOr<ObjectLibrary> back = LoadObjectLibrary(dir_.string());
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find(Bin()), std::string::npos);
  EXPECT_NE(back.status().message().find("truncated"), std::string::npos);
}

TEST_F(ObjectLibraryIoTest, OtherVersionNamesTheFile) {
  {
    std::fstream f(Bin(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);
    const uint32_t v = 99;
    f.write(reinterpret_cast<const char*>(&v), 4);
  }
  StatusOr<ObjectLibrary> back = LoadObjectLibrary(dir_.string());
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find(Bin()), std::string::npos);
  EXPECT_NE(back.status().message().find("version 99"), std::string::npos);
}

TEST_F(ObjectLibraryIoTest, MissingFilesAreNamed) {
  std::filesystem::remove(Bin());
  StatusOr<ObjectLibrary> back = LoadObjectLibrary(dir_.string());
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find(Bin()), std::string::npos);
  std::filesystem::remove(Yaml());
  back = LoadObjectLibrary(dir_.string());
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find(Yaml()), std::string::npos);
}

TEST_F(ObjectLibraryIoTest, CountsDisagreeingWithTheYamlAreNamed) {
  // Another library's bin beside this yaml: the counts disagree.
  ObjectLibrary smaller = lib_;
  smaller.objects.pop_back();
  const std::filesystem::path other = dir_ / "other";
  ASSERT_TRUE(SaveObjectLibrary(smaller, other.string()).ok());
  std::filesystem::copy_file(other / "clusters.bin", Bin(),
                             std::filesystem::copy_options::overwrite_existing);
  StatusOr<ObjectLibrary> back = LoadObjectLibrary(dir_.string());
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find(Bin()), std::string::npos);
  EXPECT_NE(back.status().message().find(Yaml()), std::string::npos);
}

TEST_F(ObjectLibraryIoTest, ExportWritesClustersAndBoxes) {
  const std::filesystem::path out = dir_ / "ply";
  StatusOr<int> n = ExportObjectPly(lib_, out.string());
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  EXPECT_EQ(*n, Summarize(lib_).clusters + 3);
  std::ifstream box(out / "object_1_box.ply");
  std::string text((std::istreambuf_iterator<char>(box)), {});
  EXPECT_NE(text.find("element edge 12"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "object_3_cluster_0.ply"));
}

}  // namespace
}  // namespace rir
