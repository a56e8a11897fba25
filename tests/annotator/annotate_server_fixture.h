#pragma once
// The annotator's HTTP server in-process on an ephemeral port, for the
// annotate_server_*_test files: a bundle of the synthetic sequence (4 tasks,
// 320 x 240), a file outside it (secret.txt, "TOP-SECRET"), a client that
// sends what the served page sends, and raw sockets for requests no client
// library would make.

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "tools/annotate_server.h"

// Last: <httplib.h> brings in <resolv.h>, whose `_res` macro breaks Eigen
// headers included after it.
#include <httplib.h>

namespace rir::annotate::testing {

std::string ReadAll(const std::string& path);

// A LabelMe document for cam0_000000 (320 x 240) with `n` triangles; with
// `pad_bytes` > 0 it carries an extra key of that many 'x' (the document
// stays valid LabelMe, only larger).
std::string Doc(int n, const std::string& label = "box", size_t pad_bytes = 0);

// Sends `request` as it is on a new connection to 127.0.0.1:`port` and
// returns everything the server answers until it closes ("" when the
// connection fails).
std::string RawExchange(int port, const std::string& request);

// The status code of a raw reply, -1 when it is not HTTP/1.1.
int StatusOf(const std::string& reply);

// A request line and headers, with the Host, Origin and token the served
// page would send unless `extra` replaces them (a header with an empty
// value in `extra` is left out).
std::string RequestHead(const std::string& method, const std::string& target,
                        const httplib::Headers& base,
                        const httplib::Headers& extra = {});

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  // Changes the server's options before it starts (port 0, 64 KiB limit).
  virtual void Configure(ServeOptions*) {}
  // A save as the page makes it (JSON, token, same-origin).
  httplib::Result Put(const std::string& body,
                      const std::string& id = "cam0_000000");
  // The headers of the page's save: Host, Origin and the session token.
  httplib::Headers PageHeaders() const;
  int port() const { return server_->port(); }

  std::filesystem::path root_;
  std::unique_ptr<AnnotateServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  std::string annotation_;  // bundle/tasks/cam0_000000.json
  std::string token_;       // as the served page holds it
};

}  // namespace rir::annotate::testing
