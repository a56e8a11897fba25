// The annotator's HTTP server in-process on an ephemeral port: page and
// API, body limit, validation keeping the old file, and concurrent saves
// never tearing a file. Paths: annotate_server_paths_test.cc; bodies of
// every transfer encoding: annotate_server_body_test.cc; Host, Origin and
// token: annotate_server_origin_test.cc.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "engine/vision/io/labelme.h"
#include "tests/annotator/annotate_server_fixture.h"

namespace rir::annotate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Doc;
using testing::ReadAll;
using testing::ServerTest;

TEST_F(ServerTest, ServesPageTasksAndImages) {
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<title>rir annotator</title>"), std::string::npos);
  EXPECT_EQ(client_->Get("/annotator.js")->status, 200);
  auto tasks = client_->Get("/api/tasks");
  ASSERT_TRUE(tasks);
  json j = json::parse(tasks->body);
  EXPECT_EQ(j["total"], 4);
  EXPECT_EQ(j["done"], 0);
  EXPECT_EQ(j["categories"], json({"box", "mug", "table"}));
  const std::string url = j["tasks"][0]["image_url"];
  auto img = client_->Get(url.c_str());
  ASSERT_TRUE(img);
  EXPECT_EQ(img->status, 200);
  EXPECT_EQ(img->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(img->body,
            ReadAll((root_ / "bundle/tasks/cam0_000000.png").string()));
}

TEST_F(ServerTest, SaveValidatesWritesAndCountsProgress) {
  auto res = Put(Doc(2));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << res->body;
  StatusOr<LabelMeDocument> doc = ReadLabelMe(annotation_);
  ASSERT_TRUE(doc.ok()) << doc.status();
  ASSERT_EQ(doc->shapes.size(), 2u);
  EXPECT_EQ(doc->shapes[1].group_id, 2);
  EXPECT_DOUBLE_EQ(doc->shapes[1].points[1].x, 61);
  json tasks = json::parse(client_->Get("/api/tasks")->body);
  EXPECT_EQ(tasks["done"], 1);
  EXPECT_EQ(
      json::parse(client_->Get("/api/annotation/cam0_000000")->body)["shapes"]
          .size(),
      2u);
  // A new label typed by the annotator shows up as a category.
  ASSERT_EQ(Put(Doc(1, "kettle"), "cam0_000000")->status, 200);
  tasks = json::parse(client_->Get("/api/tasks")->body);
  EXPECT_EQ(tasks["new_categories"], json({"kettle"}));
}

TEST_F(ServerTest, BadDocumentsAreRejectedAndTheOldFileStays) {
  ASSERT_EQ(Put(Doc(1))->status, 200);
  const std::string good = ReadAll(annotation_);
  json two_points = json::parse(Doc(1));
  two_points["shapes"][0]["points"] = {{1, 1}, {5, 5}};
  json outside = json::parse(Doc(1));
  outside["shapes"][0]["points"][0] = {400, 10};
  json wrong_image = json::parse(Doc(1));
  wrong_image["imagePath"] = "cam1_000002.png";
  json wrong_size = json::parse(Doc(1));
  wrong_size["imageWidth"] = 640;
  for (const std::string& bad :
       {std::string("{\"shapes\": [oops"), std::string("[]"), two_points.dump(),
        outside.dump(), wrong_image.dump(), wrong_size.dump(),
        Doc(1).substr(0, 60)}) {
    auto res = Put(bad);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << bad;
    EXPECT_NE(json::parse(res->body)["error"].get<std::string>().find(
                  "cam0_000000.json"),
              std::string::npos)
        << res->body;
    EXPECT_EQ(ReadAll(annotation_), good);
  }
  // Only JSON saves: a cross-site form post (text/plain) is refused.
  auto form = client_->Put("/api/annotation/cam0_000000", Doc(3), "text/plain");
  EXPECT_EQ(form->status, 415);
  EXPECT_EQ(ReadAll(annotation_), good);
  EXPECT_EQ(Put(Doc(1), "nosuchtask")->status, 404);
}

TEST_F(ServerTest, OversizedBodiesGet413) {
  ASSERT_EQ(Put(Doc(1))->status, 200);
  const std::string good = ReadAll(annotation_);
  auto res = Put(Doc(1, "box", 70 * 1024));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(ReadAll(annotation_), good);
}

TEST_F(ServerTest, ConcurrentSavesNeverTearTheFile) {
  constexpr int kWriters = 6, kSaves = 25;
  std::set<std::string> valid;  // what FormatLabelMe makes of each body
  for (int n = 1; n <= kWriters; ++n) {
    StatusOr<LabelMeDocument> d = ParseLabelMe(Doc(n), "test");
    ASSERT_TRUE(d.ok());
    valid.insert(FormatLabelMe(*d));
  }
  valid.insert(ReadAll(annotation_));  // the empty document of the export
  std::atomic<bool> stop{false};
  std::atomic<int> torn{0}, reads{0}, failures{0};
  // Every read of the file must see one complete document, never a mix.
  std::thread reader([&] {
    while (!stop) {
      if (!valid.count(ReadAll(annotation_))) ++torn;
      ++reads;
    }
  });
  std::vector<std::thread> writers;
  for (int w = 1; w <= kWriters; ++w) {
    writers.emplace_back([&, w] {
      httplib::Client c("127.0.0.1", server_->port());
      c.set_default_headers(PageHeaders());
      for (int i = 0; i < kSaves; ++i) {
        auto r =
            c.Put("/api/annotation/cam0_000000", Doc(w), "application/json");
        if (!r || r->status != 200) ++failures;
      }
    });
  }
  for (std::thread& t : writers) t.join();
  stop = true;
  reader.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(torn, 0) << "of " << reads << " reads";
  EXPECT_GT(reads, 0);
  EXPECT_EQ(valid.count(ReadAll(annotation_)), 1u);
  for (const auto& e : fs::directory_iterator(root_ / "bundle/tasks")) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace rir::annotate
