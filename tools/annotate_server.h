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
//  - a save is parsed and checked as LabelMe (engine/vision/labelme.h)
//    against the task's image name and size; a bad document gets 400 with
//    the reason and the file on disk stays as it was. Good documents are
//    written atomically (temp file + rename) under a per-task mutex, so two
//    browsers saving at once never tear a file: the last complete write wins;
//  - paths are resolved inside the bundle only: "..", absolute paths,
//    backslashes, NUL and symlinks that lead out are refused (400 / 403),
//    after URL decoding (so %2e%2e is "..");
//  - request bodies above `max_body_bytes` get 413;
//  - saves must be application/json, which a cross-site page cannot send
//    without a CORS preflight this server never grants;
//  - the default host is 127.0.0.1: nothing is exposed to the network
//    unless asked for.
// "done" of a task: its annotation holds at least one shape.

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "engine/runtime/status.h"
#include "tools/annotate_bundle.h"

namespace httplib {
class Server;
}

namespace rir::annotate {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8765;  // 0 = any free port (see port())
  size_t max_body_bytes = 4 << 20;
  int threads = 8;  // request worker threads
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

 private:
  AnnotateServer() = default;
  void SetUpRoutes();

  Bundle bundle_;
  ServeOptions options_;
  int port_ = -1;
  std::unique_ptr<httplib::Server> server_;
  // One mutex per task id, made at Create: the map itself never changes
  // while serving, so lookups need no lock.
  std::map<std::string, std::unique_ptr<std::mutex>> task_locks_;
  std::map<std::string, const Task*> tasks_by_id_;
};

// Maps a URL path below the bundle ("tasks/a.png") to a file inside
// `bundle_dir`. 400 for syntactically bad paths ("..", absolute, "\",
// NUL), 403 when the resolved file lies outside the bundle (symlink), 404
// when missing. Returns the HTTP status; on 200 sets *file.
int ResolveBundlePath(const std::string& bundle_dir, const std::string& rel,
                      std::string* file);

}  // namespace rir::annotate
