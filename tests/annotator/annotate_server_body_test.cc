// The body limit of the annotator's server holds for every way a body can
// come: Content-Length, chunked, read-until-close, gzip-compressed; and the
// server stops reading an oversized body instead of buffering it: it
// answers 413 and closes while the client is still sending.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "tests/annotator/annotate_server_fixture.h"

namespace rir::annotate {
namespace {

using testing::Doc;
using testing::RawExchange;
using testing::ReadAll;
using testing::RequestHead;
using testing::ServerTest;
using testing::StatusOf;

std::string Chunked(const std::string& body, size_t chunk) {
  std::string out;
  for (size_t i = 0; i < body.size(); i += chunk) {
    const std::string part = body.substr(i, chunk);
    char size[32];
    std::snprintf(size, sizeof(size), "%zx\r\n", part.size());
    out += size + part + "\r\n";
  }
  return out + "0\r\n\r\n";
}

class BodyTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    ASSERT_EQ(Put(Doc(1))->status, 200);
    good_ = ReadAll(annotation_);
  }
  std::string good_;  // the annotation on disk before each bad request
};

TEST_F(BodyTest, ChunkedBodyAboveTheLimitGets413) {
  // A valid LabelMe document, only too large (200 KiB, the limit is 64).
  const std::string body = Chunked(Doc(2, "box", 200 * 1024), 8 * 1024);
  const std::string reply = RawExchange(
      port(), RequestHead("PUT", "/api/annotation/cam0_000000", PageHeaders(),
                          {{"Content-Type", "application/json"},
                           {"Transfer-Encoding", "chunked"}}) +
                  body);
  EXPECT_EQ(StatusOf(reply), 413) << reply.substr(0, 300);
  EXPECT_NE(reply.find("above the limit of 65536 bytes"), std::string::npos)
      << reply.substr(0, 300);
  EXPECT_EQ(ReadAll(annotation_), good_);
  // A chunked body within the limit still saves.
  const std::string ok = RawExchange(
      port(), RequestHead("PUT", "/api/annotation/cam0_000000", PageHeaders(),
                          {{"Content-Type", "application/json"},
                           {"Transfer-Encoding", "chunked"}}) +
                  Chunked(Doc(3), 100));
  EXPECT_EQ(StatusOf(ok), 200) << ok;
}

TEST_F(BodyTest, GzipBodyIsLimitedAfterDecompression) {
  // 1 MiB of document that gzip makes a few KiB: the limit is on what the
  // server would have to hold, not on the bytes on the wire.
  client_->set_compress(true);
  auto res = Put(Doc(2, "box", 1 << 20));
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 413) << res->body;
  EXPECT_EQ(ReadAll(annotation_), good_);
  EXPECT_EQ(Put(Doc(3))->status, 200);  // a small compressed save works
}

// Sends `head` and then up to `total` bytes of body (chunked or raw) in
// 1 MiB pieces, reading the reply as it comes; stops when the server
// answered or closed. Returns the reply and sets *sent.
std::string SendUntilRefused(int port, const std::string& head, bool chunked,
                             size_t total, size_t* sent) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{30, 0};  // a hung server fails the test, not the run
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
  *sent = 0;
  std::string reply;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return reply;
  }
  std::string piece(1 << 20, 'x');
  if (chunked) piece = "100000\r\n" + piece + "\r\n";
  bool open = ::send(fd, head.data(), head.size(), MSG_NOSIGNAL) > 0;
  char buf[4096];
  auto read_ready = [&] {
    pollfd p{fd, POLLIN, 0};
    while (::poll(&p, 1, 0) == 1) {
      const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) return false;
      reply.append(buf, n);
    }
    return true;
  };
  while (open && *sent < total && reply.empty()) {
    const ssize_t n = ::send(fd, piece.data(), piece.size(), MSG_NOSIGNAL);
    if (n <= 0) break;
    *sent += static_cast<size_t>(n);
    open = read_ready();
  }
  if (chunked) (void)!::send(fd, "0\r\n\r\n", 5, MSG_NOSIGNAL);
  ::shutdown(fd, SHUT_WR);  // a body without length ends here
  for (ssize_t n; (n = ::recv(fd, buf, sizeof(buf), 0)) > 0;) {
    reply.append(buf, n);
  }
  ::close(fd);
  return reply;
}

TEST_F(BodyTest, OversizedBodiesAreRefusedBeforeTheyAreAllSent) {
  // 256 MiB offered; the socket buffers of loopback hold at most ~36 MiB
  // (tcp_rmem 32 MiB + tcp_wmem 4 MiB at their maxima), so a server that
  // stops reading at the limit lets far less than 64 MiB be sent. A server
  // that buffers the body takes all of it.
  constexpr size_t kOffered = size_t{256} << 20, kBound = size_t{64} << 20;
  struct Case {
    const char* name;
    const char* method;
    const char* target;
    httplib::Headers headers;
    bool chunked;
  };
  const Case cases[] = {
      {"chunked",
       "PUT",
       "/api/annotation/cam0_000000",
       {{"Transfer-Encoding", "chunked"}},
       true},
      {"content-length",
       "PUT",
       "/api/annotation/cam0_000000",
       {{"Content-Length", std::to_string(kOffered)}},
       false},
      {"until close", "PUT", "/api/annotation/cam0_000000", {}, false},
      {"chunked, not a save",
       "PUT",
       "/api/tasks",
       {{"Transfer-Encoding", "chunked"}},
       true},
      {"chunked POST, no route",
       "POST",
       "/nowhere",
       {{"Transfer-Encoding", "chunked"}},
       true},
  };
  for (const Case& c : cases) {
    httplib::Headers extra = c.headers;
    extra.emplace("Content-Type", "application/json");
    size_t sent = 0;
    const std::string reply = SendUntilRefused(
        port(), RequestHead(c.method, c.target, PageHeaders(), extra),
        c.chunked, kOffered, &sent);
    const int status = StatusOf(reply);
    EXPECT_TRUE(status == 413 || status == 405)
        << c.name << ": " << reply.substr(0, 300);
    EXPECT_LT(sent, kBound) << c.name << ": the server read on";
    std::printf("%s: %d after %.1f MiB sent of %zu\n", c.name, status,
                sent / 1048576.0, kOffered >> 20);
    EXPECT_EQ(ReadAll(annotation_), good_) << c.name;
  }
  // The server serves on.
  EXPECT_EQ(Put(Doc(3))->status, 200);
}

}  // namespace
}  // namespace rir::annotate
