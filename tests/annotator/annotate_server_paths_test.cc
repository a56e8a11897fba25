// Every route of the annotator's server that reads or writes a file keeps
// to the bundle: traversal in the URL, and symbolic links inside the bundle
// that lead out of it (to a file, to a folder), for GET /bundle/, GET and
// PUT /api/annotation/<id> and the annotations /api/tasks reads.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/annotator/annotate_server_fixture.h"

namespace rir::annotate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Doc;
using testing::RawExchange;
using testing::ReadAll;
using testing::RequestHead;
using testing::ServerTest;
using testing::StatusOf;

class PathsTest : public ServerTest {
 protected:
  // A raw GET (no client library normalises the path); 999 when the reply
  // shows the content of a file outside the bundle.
  int RawStatus(const std::string& target) {
    const std::string reply =
        RawExchange(port(), RequestHead("GET", target, PageHeaders()));
    if (reply.find("TOP-SECRET") != std::string::npos) return 999;
    return StatusOf(reply);
  }
  // A LabelMe file outside the bundle, valid for cam0_000000, whose label
  // must never reach a client.
  fs::path OutsideAnnotation() {
    const fs::path p = root_ / "outside.json";
    std::ofstream(p) << Doc(1, "TOP-SECRET-LABEL");
    return p;
  }
  std::string ErrorOf(const httplib::Result& res) {
    return json::parse(res->body, nullptr, false).value("error", "");
  }
};

TEST_F(PathsTest, TraversalInTheUrlIsRefused) {
  EXPECT_EQ(RawStatus("/bundle/tasks.json"), 200);  // control
  for (const char* target :
       {"/bundle/../secret.txt", "/bundle/tasks/../../secret.txt",
        "/bundle/%2e%2e/secret.txt", "/bundle/%2E%2E%2Fsecret.txt",
        "/bundle/tasks/%2e%2e/%2e%2e/secret.txt", "/bundle//etc/passwd",
        "/bundle/%2Fetc%2Fpasswd", "/bundle/..%5csecret.txt",
        "/api/annotation/..%2F..%2Fsecret", "/api/annotation/%2e%2e"}) {
    const int status = RawStatus(target);
    EXPECT_TRUE(status == 400 || status == 403 || status == 404)
        << target << " -> " << status;
  }
  // Saving through a traversal id never writes outside.
  auto res = client_->Put("/api/annotation/..%2F..%2Fsecret.txt", Doc(1),
                          "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(ReadAll((root_ / "secret.txt").string()), "TOP-SECRET");
}

TEST_F(PathsTest, BundleFilesBehindOutsideLinksAreRefused) {
  fs::create_symlink(root_ / "secret.txt", root_ / "bundle/tasks/link.txt");
  EXPECT_EQ(RawStatus("/bundle/tasks/link.txt"), 403);
  fs::create_directory_symlink(root_, root_ / "bundle/up");
  EXPECT_EQ(RawStatus("/bundle/up/secret.txt"), 403);
}

TEST_F(PathsTest, AnnotationLinkedOutsideIsNotRead) {
  for (const fs::path& target : {root_ / "secret.txt", OutsideAnnotation()}) {
    fs::remove(annotation_);
    fs::create_symlink(target, annotation_);
    auto res = client_->Get("/api/annotation/cam0_000000");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 403) << target;
    EXPECT_EQ(res->body.find("TOP-SECRET"), std::string::npos) << res->body;
    EXPECT_NE(ErrorOf(res).find("tasks/cam0_000000.json leads outside"),
              std::string::npos)
        << res->body;
  }
  // The other tasks still open.
  EXPECT_EQ(client_->Get("/api/annotation/cam1_000000")->status, 200);
}

TEST_F(PathsTest, TaskListDoesNotReadThroughOutsideLinks) {
  fs::remove(annotation_);
  fs::create_symlink(OutsideAnnotation(), annotation_);
  auto res = client_->Get("/api/tasks");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_EQ(res->body.find("TOP-SECRET"), std::string::npos) << res->body;
  const json j = json::parse(res->body);
  EXPECT_EQ(j["done"], 0);
  EXPECT_EQ(j["tasks"][0]["id"], "cam0_000000");
  EXPECT_EQ(j["tasks"][0]["done"], false);
  EXPECT_NE(j["tasks"][0].value("error", "").find("leads outside the bundle"),
            std::string::npos)
      << j["tasks"][0];
  EXPECT_FALSE(j["tasks"][1].contains("error"));
}

TEST_F(PathsTest, SaveNeverWritesThroughALink) {
  // To a file outside: refused, the link and its target stay as they were.
  const fs::path outside = OutsideAnnotation();
  const std::string before = ReadAll(outside.string());
  fs::remove(annotation_);
  fs::create_symlink(outside, annotation_);
  auto res = Put(Doc(2));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403) << res->body;
  EXPECT_NE(ErrorOf(res).find("symbolic link"), std::string::npos) << res->body;
  EXPECT_TRUE(fs::is_symlink(annotation_));
  EXPECT_EQ(ReadAll(outside.string()), before);
  // To a file inside the bundle: refused too (the save would replace the
  // link by a file, and the annotator would not see the change at the
  // link's target).
  fs::remove(annotation_);
  fs::create_symlink("cam1_000000.json", annotation_);
  const std::string inside_before =
      ReadAll((root_ / "bundle/tasks/cam1_000000.json").string());
  EXPECT_EQ(Put(Doc(2))->status, 403);
  EXPECT_TRUE(fs::is_symlink(annotation_));
  EXPECT_EQ(ReadAll((root_ / "bundle/tasks/cam1_000000.json").string()),
            inside_before);
}

TEST_F(PathsTest, SaveNeverWritesIntoAFolderLinkedOutside) {
  // tasks/ itself is a link to a folder outside the bundle.
  fs::rename(root_ / "bundle/tasks", root_ / "elsewhere");
  fs::create_directory_symlink(root_ / "elsewhere", root_ / "bundle/tasks");
  const fs::path outside_file = root_ / "elsewhere/cam0_000000.json";
  const std::string before = ReadAll(outside_file.string());
  auto res = Put(Doc(2));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403) << res->body;
  EXPECT_EQ(ReadAll(outside_file.string()), before);
  EXPECT_EQ(client_->Get("/api/annotation/cam0_000000")->status, 403);
  EXPECT_EQ(RawStatus("/bundle/tasks/cam0_000000.png"), 403);
}

TEST_F(PathsTest, SaveNeverWritesThroughALinkAtItsTempName) {
  // A bundle can hold links at the names the atomic write would use for
  // its temp file (<file>.tmp.<pid>.<n>; this process serves, and it has
  // made fewer than 1000 temp files so far: each test's bundle export
  // makes about 30).
  const fs::path outside = OutsideAnnotation();
  const std::string before = ReadAll(outside.string());
  for (int n = 0; n < 1000; ++n) {
    fs::create_symlink(outside, annotation_ + ".tmp." +
                                    std::to_string(::getpid()) + "." +
                                    std::to_string(n));
  }
  auto res = Put(Doc(2));
  ASSERT_TRUE(res);
  EXPECT_NE(res->status, 200) << res->body;
  EXPECT_EQ(ReadAll(outside.string()), before);
  EXPECT_FALSE(fs::is_symlink(annotation_));
}

}  // namespace
}  // namespace rir::annotate
