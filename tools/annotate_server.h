#pragma once
// The browser annotator's HTTP server (`rir annotate serve`), on
// cpp-httplib. It serves one task bundle (annotate_bundle.h):
//
//   GET  /                       the annotator page (embedded in the binary)
//   GET  /annotator.js|.css      its script and style
//   GET  /api/tasks              {"tasks": [{id, camera, tick, width, height,
//                                 image_url, shapes, done}], "categories",
//                                 "done", "total"}
//   GET  /api/annotation/<id>    the task's LabelMe JSON
//   PUT  /api/annotation/<id>    save it (Content-Type: application/json)
//   GET  /bundle/<path>          a file of the bundle (the images)
//
// Safety rules (docs/annotator.md):
//  - a save is parsed and checked as LabelMe (engine/vision/io/labelme.h)
//    against the task's image name and size; a bad document gets 400 with
//    the reason and the file on disk stays as it was. Good documents are
//    written atomically (temp file + rename) under a per-task mutex, so two
//    browsers saving at once never tear a file: the last complete write wins;
//  - every route that reads or writes a file resolves it inside the bundle
//    (annotate_guard.h): "..", absolute paths, backslashes and NUL are 400,
//    after URL decoding (so %2e%2e is ".."); a file or folder whose
//    symlinks lead out is 403 (GET /bundle/, GET and PUT /api/annotation/,
//    and /api/tasks reports it per task instead of reading it); a save
//    never writes through a symlink nor replaces one (403);
//  - request bodies above `max_body_bytes` get 413 however they come
//    (Content-Length, chunked, until close, gzip or br content encoding:
//    the limit is on the decoded bytes). The server stops reading at the
//    limit and closes the connection, so memory stays bounded; only saves
//    take a body (405 for any other request with one);
//  - requests whose Host is not a name of this server get 403 (DNS
//    rebinding): the bound host; 127.0.0.1, localhost and [::1] when that
//    is loopback or all interfaces; the address the connection came in
//    on; and `allowed_hosts`; always with the server's port;
//  - saves (PUT/POST) need an Origin, else a Referer, of this server when
//    they carry one, the session token in header X-Rir-Token (random per
//    server, embedded in the served page), and Content-Type
//    application/json (415); else 403. A cross-site page can neither
//    forge these nor read the page to learn the token;
//  - the default host is 127.0.0.1: nothing is exposed to the network
//    unless asked for.
// "done" of a task: its annotation holds at least one shape.

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "tools/annotate_bundle.h"
#include "tools/annotate_guard.h"

namespace httplib {
class Server;
class ContentReader;
struct Request;
struct Response;
}  // namespace httplib

namespace rir::annotate {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8765;  // 0 = any free port (see port())
  size_t max_body_bytes = 4 << 20;
  int threads = 8;  // request worker threads
  // More names the server answers to (--allow-host): a host name or IP
  // address, without port.
  std::vector<std::string> allowed_hosts;
};

class AnnotateServer {
 public:
  // Reads the bundle in `dir` (ReadBundle) and sets up the routes.
  static StatusOr<std::unique_ptr<AnnotateServer>> Create(
      const std::string& dir, const ServeOptions& options);
  ~AnnotateServer();

  // Binds the socket; afterwards port() is the real port.
  Status Bind();
  int port() const { return port_; }
  // Serves until Stop() (from any thread). Call after Bind().
  Status Run();
  void Stop();

  const Bundle& bundle() const { return bundle_; }
  // The session token saves must carry (embedded in the served page).
  const std::string& token() const { return guard_.token; }

 private:
  AnnotateServer() = default;
  Status SetUpRoutes();
  void GetTasks(httplib::Response& res) const;
  void GetAnnotation(const std::string& id, httplib::Response& res) const;
  void Save(const httplib::Request& req, httplib::Response& res,
            const httplib::ContentReader& reader);

  Bundle bundle_;
  ServeOptions options_;
  RequestGuard guard_;  // hosts filled in at Bind (the port is known then)
  int port_ = -1;
  std::unique_ptr<httplib::Server> server_;
  // One mutex per task id, made at Create: the map itself never changes
  // while serving, so lookups need no lock.
  std::map<std::string, std::unique_ptr<std::mutex>> task_locks_;
  std::map<std::string, const Task*> tasks_by_id_;
};

}  // namespace rir::annotate
