#include "tests/annotator/annotate_server_fixture.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "tests/annotator/annotator_test_data.h"

namespace rir::annotate::testing {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::string Doc(int n, const std::string& label, size_t pad_bytes) {
  json shapes = json::array();
  for (int i = 0; i < n; ++i) {
    shapes.push_back({{"label", label},
                      {"points", {{10 + i, 10}, {60 + i, 12}, {30 + i, 50}}},
                      {"group_id", i + 1},
                      {"shape_type", "polygon"},
                      {"flags", json::object()}});
  }
  json doc = {{"version", "5.2.1"},   {"flags", json::object()},
              {"shapes", shapes},     {"imagePath", "cam0_000000.png"},
              {"imageData", nullptr}, {"imageHeight", 240},
              {"imageWidth", 320}};
  if (pad_bytes > 0) doc["pad"] = std::string(pad_bytes, 'x');
  return doc.dump();
}

std::string RawExchange(int port, const std::string& request) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{20, 0};  // a hung server fails the test, not the run
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return "";
  }
  // Errors are ignored: a server that refuses early closes while this is
  // still sending, and its answer is read below all the same.
  (void)!::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string reply;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof(buf), 0)) > 0;) {
    reply.append(buf, n);
  }
  ::close(fd);
  return reply;
}

int StatusOf(const std::string& reply) {
  if (reply.compare(0, 9, "HTTP/1.1 ") != 0 || reply.size() < 12) return -1;
  return std::stoi(reply.substr(9, 3));
}

std::string RequestHead(const std::string& method, const std::string& target,
                        const httplib::Headers& base,
                        const httplib::Headers& extra) {
  httplib::Headers headers = extra;
  for (const auto& [name, value] : base) {
    if (!extra.count(name)) headers.emplace(name, value);
  }
  std::string head = method + " " + target + " HTTP/1.1\r\n";
  for (const auto& [name, value] : headers) {
    if (!value.empty()) head += name + ": " + value + "\r\n";
  }
  return head + "Connection: close\r\n\r\n";
}

void ServerTest::SetUp() {
  root_ = fs::temp_directory_path() /
          ("rir_server_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(root_);
  ASSERT_TRUE(WriteSyntheticSequence((root_ / "seq").string()).ok());
  ExportOptions ex;
  ex.place = (root_ / "seq").string();
  ex.out = (root_ / "bundle").string();
  ex.stride = 2;
  ASSERT_TRUE(ExportBundle(ex).ok());
  std::ofstream(root_ / "secret.txt") << "TOP-SECRET";
  ServeOptions opt;
  opt.port = 0;
  opt.max_body_bytes = 64 * 1024;
  Configure(&opt);
  auto server = AnnotateServer::Create(ex.out, opt);
  ASSERT_TRUE(server.ok()) << server.status();
  server_ = std::move(*server);
  ASSERT_TRUE(server_->Bind().ok());
  thread_ = std::thread([this] { (void)server_->Run(); });
  client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
  annotation_ = (root_ / "bundle/tasks/cam0_000000.json").string();
  // The token the page carries, as its script finds it.
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  std::smatch m;
  if (std::regex_search(
          page->body, m,
          std::regex(
              R"re(<meta name="rir-session-token" content="([^"]*)">)re"))) {
    token_ = m[1];
  }
  client_->set_default_headers(PageHeaders());
}

void ServerTest::TearDown() {
  server_->Stop();
  thread_.join();
  fs::remove_all(root_);
}

httplib::Headers ServerTest::PageHeaders() const {
  const std::string host = "127.0.0.1:" + std::to_string(port());
  return {
      {"Host", host}, {"Origin", "http://" + host}, {"X-Rir-Token", token_}};
}

httplib::Result ServerTest::Put(const std::string& body,
                                const std::string& id) {
  return client_->Put(("/api/annotation/" + id).c_str(), body,
                      "application/json");
}

}  // namespace rir::annotate::testing
