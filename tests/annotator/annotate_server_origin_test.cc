// The annotator's server answers only to its own names (DNS rebinding),
// takes saves only from its own page (Origin, Referer: cross-site request
// forgery) and only with the session token the served page carries.

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <regex>

#include "tests/annotator/annotate_server_fixture.h"

namespace rir::annotate {
namespace {

using nlohmann::json;
using testing::Doc;
using testing::RawExchange;
using testing::ReadAll;
using testing::RequestHead;
using testing::ServerTest;
using testing::StatusOf;

class OriginTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    ASSERT_EQ(Put(Doc(1))->status, 200);
    good_ = ReadAll(annotation_);
  }
  // A raw request with the page's headers, `extra` replacing some.
  std::string Raw(const std::string& method, const std::string& target,
                  const httplib::Headers& extra, const std::string& body = "") {
    httplib::Headers h = extra;
    if (!body.empty()) {
      h.emplace("Content-Type", "application/json");
      h.emplace("Content-Length", std::to_string(body.size()));
    }
    return RawExchange(port(),
                       RequestHead(method, target, PageHeaders(), h) + body);
  }
  std::string Save(const httplib::Headers& extra) {
    return Raw("PUT", "/api/annotation/cam0_000000", extra, Doc(4));
  }
  std::string P() const { return std::to_string(port()); }
  std::string good_;
};

TEST_F(OriginTest, PageCarriesARandomSessionToken) {
  EXPECT_TRUE(std::regex_match(token_, std::regex("[0-9a-f]{32}"))) << token_;
}

TEST_F(OriginTest, ForeignHostIsRefused) {
  const std::string foreign = "attacker.com:" + P();
  for (const char* target :
       {"/", "/annotator.js", "/api/tasks", "/api/annotation/cam0_000000",
        "/bundle/tasks.json"}) {
    const std::string reply = Raw("GET", target, {{"Host", foreign}});
    EXPECT_EQ(StatusOf(reply), 403) << target << ": " << reply.substr(0, 200);
    EXPECT_NE(reply.find("Host 'attacker.com:" + P() +
                         "' is not a name of this server"),
              std::string::npos)
        << reply;
    EXPECT_NE(reply.find("--allow-host"), std::string::npos) << reply;
  }
  // A rebinding page saves with its own Host and Origin (and, having read
  // the page through the rebound name, even the token).
  const std::string save =
      Save({{"Host", foreign}, {"Origin", "http://" + foreign}});
  EXPECT_EQ(StatusOf(save), 403) << save;
  EXPECT_EQ(ReadAll(annotation_), good_);
  // Our address with another port, no Host at all, a malformed Host.
  for (const std::string& host :
       {"127.0.0.1:" + std::to_string(port() + 1), std::string(""),
        std::string("127.0.0.1:"), "127.0.0.1:" + P() + "@attacker.com"}) {
    EXPECT_EQ(StatusOf(Raw("GET", "/api/tasks", {{"Host", host}})), 403)
        << "'" << host << "'";
  }
  EXPECT_NE(Raw("GET", "/", {{"Host", ""}}).find("without a Host header"),
            std::string::npos);
}

TEST_F(OriginTest, LoopbackNamesAreServed) {
  for (const std::string& host : {"127.0.0.1:" + P(), "localhost:" + P(),
                                  "LOCALHOST:" + P(), "[::1]:" + P()}) {
    EXPECT_EQ(StatusOf(Raw("GET", "/api/tasks", {{"Host", host}})), 200)
        << host;
  }
  const std::string save = Save(
      {{"Host", "localhost:" + P()}, {"Origin", "http://localhost:" + P()}});
  EXPECT_EQ(StatusOf(save), 200) << save;
  EXPECT_EQ(json::parse(ReadAll(annotation_))["shapes"].size(), 4u);
}

TEST_F(OriginTest, CrossSiteSavesAreRefused) {
  const std::string self = "http://127.0.0.1:" + P();
  const httplib::Headers bad[] = {
      {{"Origin", "http://attacker.com"}},
      {{"Origin", "null"}},  // sandboxed frames, file:// pages
      {{"Origin", "https://127.0.0.1:" + P()}},
      {{"Origin", "http://127.0.0.1:" + P() + ".attacker.com"}},
      {{"Origin", ""}, {"Referer", "http://attacker.com/page.html"}},
  };
  for (const httplib::Headers& h : bad) {
    const std::string reply = Save(h);
    EXPECT_EQ(StatusOf(reply), 403) << h.begin()->second << ": " << reply;
    EXPECT_NE(reply.find("cross-site save refused"), std::string::npos)
        << reply;
    EXPECT_EQ(ReadAll(annotation_), good_);
  }
  // The page's own Referer, and a client that sends neither (curl), save.
  EXPECT_EQ(StatusOf(Save({{"Origin", ""}, {"Referer", self + "/#cam0"}})),
            200);
  EXPECT_EQ(StatusOf(Save({{"Origin", ""}})), 200);
}

TEST_F(OriginTest, SavesNeedTheSessionToken) {
  for (const std::string& token :
       {std::string(""), std::string(32, '0'),
        token_.substr(std::min<size_t>(1, token_.size())), token_ + "0"}) {
    const std::string reply = Save({{"X-Rir-Token", token}});
    EXPECT_EQ(StatusOf(reply), 403) << "'" << token << "': " << reply;
    EXPECT_NE(reply.find("session's token"), std::string::npos) << reply;
    EXPECT_EQ(ReadAll(annotation_), good_);
  }
  // POST is a save too.
  EXPECT_EQ(StatusOf(Raw("POST", "/api/annotation/cam0_000000",
                         {{"X-Rir-Token", ""}}, Doc(4))),
            403);
  EXPECT_EQ(ReadAll(annotation_), good_);
  const std::string ok = Save({});
  EXPECT_EQ(StatusOf(ok), 200) << ok;
  EXPECT_NE(ReadAll(annotation_), good_);
}

class AllowHostTest : public OriginTest {
 protected:
  void Configure(ServeOptions* opt) override {
    opt->allowed_hosts = {"Annotator.LAN", "10.1.2.3"};
  }
};

TEST_F(AllowHostTest, NamesGivenOnTheCommandLineAreServed) {
  for (const std::string& name : {"annotator.lan", "10.1.2.3"}) {
    const std::string host = name + ":" + P();
    EXPECT_EQ(StatusOf(Raw("GET", "/api/tasks", {{"Host", host}})), 200)
        << host;
    const std::string save =
        Save({{"Host", host}, {"Origin", "http://" + host}});
    EXPECT_EQ(StatusOf(save), 200) << save;
  }
  // Still with the server's port only, and still no other name.
  EXPECT_EQ(StatusOf(Raw("GET", "/api/tasks", {{"Host", "annotator.lan:1"}})),
            403);
  EXPECT_EQ(StatusOf(Raw("GET", "/", {{"Host", "evil.lan:" + P()}})), 403);
}

}  // namespace
}  // namespace rir::annotate
