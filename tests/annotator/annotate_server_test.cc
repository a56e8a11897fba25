// The annotator's HTTP server in-process on an ephemeral port: page and
// API, path traversal refused, body limit, validation keeping the old file,
// and concurrent saves never tearing a file.

#include "tools/annotate_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "engine/vision/labelme.h"
#include "tests/annotator/annotator_test_data.h"

// Last: <httplib.h> brings in <resolv.h>, whose `_res` macro breaks Eigen
// headers included after it.
#include <httplib.h>

namespace rir::annotate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// A LabelMe document for cam0_000000 (320 x 240) with `n` triangles.
std::string Doc(int n, const std::string& label = "box") {
  json shapes = json::array();
  for (int i = 0; i < n; ++i) {
    shapes.push_back({{"label", label},
                      {"points", {{10 + i, 10}, {60 + i, 12}, {30 + i, 50}}},
                      {"group_id", i + 1},
                      {"shape_type", "polygon"},
                      {"flags", json::object()}});
  }
  return json{{"version", "5.2.1"},   {"flags", json::object()},
              {"shapes", shapes},     {"imagePath", "cam0_000000.png"},
              {"imageData", nullptr}, {"imageHeight", 240},
              {"imageWidth", 320}}
      .dump();
}

// Sends a raw request line, so no client library can normalise the path.
int RawStatus(int port, const std::string& target) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  const std::string req = "GET " + target +
                          " HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                          "Connection: close\r\n\r\n";
  (void)!::write(fd, req.data(), req.size());
  std::string reply;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof(buf))) > 0;) reply.append(buf, n);
  ::close(fd);
  if (reply.compare(0, 9, "HTTP/1.1 ") != 0) return -1;
  if (reply.find("TOP-SECRET") != std::string::npos) return 999;  // leaked
  return std::stoi(reply.substr(9, 3));
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("rir_server_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    ASSERT_TRUE(testing::WriteSyntheticSequence((root_ / "seq").string()).ok());
    ExportOptions ex;
    ex.place = (root_ / "seq").string();
    ex.out = (root_ / "bundle").string();
    ex.stride = 2;
    ASSERT_TRUE(ExportBundle(ex).ok());
    std::ofstream(root_ / "secret.txt") << "TOP-SECRET";
    ServeOptions opt;
    opt.port = 0;
    opt.max_body_bytes = 64 * 1024;
    auto server = AnnotateServer::Create(ex.out, opt);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    ASSERT_TRUE(server_->Bind().ok());
    thread_ = std::thread([this] { (void)server_->Run(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    annotation_ = (root_ / "bundle/tasks/cam0_000000.json").string();
  }
  void TearDown() override {
    server_->Stop();
    thread_.join();
    fs::remove_all(root_);
  }
  httplib::Result Put(const std::string& body,
                      const std::string& id = "cam0_000000") {
    return client_->Put(("/api/annotation/" + id).c_str(), body,
                        "application/json");
  }

  fs::path root_;
  std::unique_ptr<AnnotateServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  std::string annotation_;
};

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
  std::string huge = Doc(1);
  huge.insert(huge.size() - 1,
              ",\"pad\":\"" + std::string(70 * 1024, 'x') + "\"");
  auto res = Put(huge);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(ReadAll(annotation_), good);
}

TEST_F(ServerTest, PathsOutsideTheBundleAreRefused) {
  const int port = server_->port();
  EXPECT_EQ(RawStatus(port, "/bundle/tasks.json"), 200);  // control
  for (const char* target :
       {"/bundle/../secret.txt", "/bundle/tasks/../../secret.txt",
        "/bundle/%2e%2e/secret.txt", "/bundle/%2E%2E%2Fsecret.txt",
        "/bundle/tasks/%2e%2e/%2e%2e/secret.txt", "/bundle//etc/passwd",
        "/bundle/%2Fetc%2Fpasswd", "/bundle/..%5csecret.txt",
        "/api/annotation/..%2F..%2Fsecret", "/api/annotation/%2e%2e"}) {
    const int status = RawStatus(port, target);
    EXPECT_TRUE(status == 400 || status == 403 || status == 404)
        << target << " -> " << status;
  }
  // A symlink inside the bundle that points out of it.
  fs::create_symlink(root_ / "secret.txt", root_ / "bundle/tasks/link.txt");
  EXPECT_EQ(RawStatus(port, "/bundle/tasks/link.txt"), 403);
  fs::create_directory_symlink(root_, root_ / "bundle/up");
  EXPECT_EQ(RawStatus(port, "/bundle/up/secret.txt"), 403);
  // Saving through a traversal id never writes outside.
  auto res = client_->Put("/api/annotation/..%2F..%2Fsecret.txt", Doc(1),
                          "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(ReadAll((root_ / "secret.txt").string()), "TOP-SECRET");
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
