// The annotator's HTTP server (annotate_server.h).

#include "tools/annotate_server.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/runtime/report.h"
#include "engine/vision/labelme.h"
#include "tools/annotator_assets.h"

// Last: <httplib.h> brings in <resolv.h>, whose `_res` macro breaks Eigen
// headers included after it.
#include <httplib.h>

namespace rir::annotate {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool ReadFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

void SendError(httplib::Response& res, int status, const std::string& msg) {
  res.status = status;
  res.set_content(json{{"error", msg}}.dump(), "application/json");
}

std::string MimeType(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".json") return "application/json";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

// Number of shapes in a saved annotation, -1 when it cannot be read (the
// page then shows the task as not done; the GET of it reports why).
int CountShapes(const std::string& path) {
  std::string text;
  if (!ReadFile(path, &text)) return -1;
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("shapes") || !j["shapes"].is_array()) {
    return -1;
  }
  return static_cast<int>(j["shapes"].size());
}

}  // namespace

int ResolveBundlePath(const std::string& bundle_dir, const std::string& rel,
                      std::string* file) {
  if (rel.empty() || rel[0] == '/' || rel.find('\\') != std::string::npos ||
      rel.find('\0') != std::string::npos) {
    return 400;
  }
  for (const auto& part : fs::path(rel)) {
    if (part == "..") return 400;
  }
  std::error_code ec;
  const fs::path root = fs::canonical(bundle_dir, ec);
  if (ec) return 404;
  const fs::path resolved = fs::canonical(root / rel, ec);
  if (ec) return 404;
  // Inside the root means: root's components are a prefix of resolved's.
  auto r = root.begin(), p = resolved.begin();
  for (; r != root.end(); ++r, ++p) {
    if (p == resolved.end() || *p != *r) return 403;
  }
  if (!fs::is_regular_file(resolved, ec)) return 404;
  *file = resolved.string();
  return 200;
}

AnnotateServer::~AnnotateServer() { Stop(); }

StatusOr<std::unique_ptr<AnnotateServer>> AnnotateServer::Create(
    const std::string& dir, const ServeOptions& options) {
  RIR_ASSIGN_OR_RETURN(Bundle bundle, ReadBundle(dir));
  std::unique_ptr<AnnotateServer> s(new AnnotateServer());
  s->bundle_ = std::move(bundle);
  s->options_ = options;
  for (const Task& t : s->bundle_.tasks) {
    s->task_locks_[t.id] = std::make_unique<std::mutex>();
    s->tasks_by_id_[t.id] = &t;
  }
  s->server_ = std::make_unique<httplib::Server>();
  s->server_->set_payload_max_length(options.max_body_bytes);
  const int threads = std::max(1, options.threads);
  s->server_->new_task_queue = [threads] {
    return new httplib::ThreadPool(threads);
  };
  s->SetUpRoutes();
  return s;
}

void AnnotateServer::SetUpRoutes() {
  httplib::Server& svr = *server_;
  for (const Asset& a : kAnnotatorAssets) {
    const std::string path =
        std::string(a.name) == "index.html" ? "/" : "/" + std::string(a.name);
    svr.Get(path, [a](const httplib::Request&, httplib::Response& res) {
      res.set_content(reinterpret_cast<const char*>(a.data), a.size, a.mime);
      res.set_header("Cache-Control", "no-store");
    });
  }

  svr.Get("/api/tasks",
          [this](const httplib::Request&, httplib::Response& res) {
            json tasks = json::array();
            int done = 0;
            std::set<std::string> categories(bundle_.categories.begin(),
                                             bundle_.categories.end());
            json extra = json::array();  // labels typed by annotators, in use
            for (const Task& t : bundle_.tasks) {
              const std::string path = bundle_.dir + "/" + t.annotation;
              const int shapes = CountShapes(path);
              if (shapes > 0) {
                ++done;
                auto doc = ReadLabelMe(path);
                if (doc.ok()) {
                  for (const LabelMeShape& s : doc->shapes) {
                    if (categories.insert(s.label).second)
                      extra.push_back(s.label);
                  }
                }
              }
              tasks.push_back({{"id", t.id},
                               {"camera", t.camera},
                               {"tick", t.tick},
                               {"width", t.width},
                               {"height", t.height},
                               {"image_url", "/bundle/" + t.image},
                               {"shapes", std::max(shapes, 0)},
                               {"done", shapes > 0}});
            }
            json body = {{"tasks", tasks},
                         {"categories", bundle_.categories},
                         {"new_categories", extra},
                         {"done", done},
                         {"total", bundle_.tasks.size()}};
            res.set_header("Cache-Control", "no-store");
            res.set_content(body.dump(), "application/json");
          });

  svr.Get(R"(/api/annotation/(.*))",
          [this](const httplib::Request& req, httplib::Response& res) {
            const std::string id = req.matches[1];
            if (!IsValidTaskId(id)) return SendError(res, 400, "bad task id");
            auto it = tasks_by_id_.find(id);
            if (it == tasks_by_id_.end()) {
              return SendError(res, 404, "no task '" + id + "'");
            }
            std::string text;
            if (!ReadFile(bundle_.dir + "/" + it->second->annotation, &text)) {
              text = EmptyLabelMe(*it->second);  // deleted by hand: start over
            }
            res.set_header("Cache-Control", "no-store");
            res.set_content(text, "application/json");
          });

  auto save = [this](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1];
    if (!IsValidTaskId(id)) return SendError(res, 400, "bad task id");
    auto it = tasks_by_id_.find(id);
    if (it == tasks_by_id_.end()) {
      return SendError(res, 404, "no task '" + id + "'");
    }
    const std::string type = req.get_header_value("Content-Type");
    if (type.rfind("application/json", 0) != 0) {
      return SendError(res, 415, "saves must be Content-Type application/json");
    }
    const Task& task = *it->second;
    LabelMeExpectation expect;
    expect.image_name = fs::path(task.image).filename().string();
    expect.width = task.width;
    expect.height = task.height;
    StatusOr<LabelMeDocument> doc =
        ParseLabelMe(req.body, task.annotation + " (upload)", expect);
    if (!doc.ok()) return SendError(res, 400, doc.status().ToString());
    const std::string path = bundle_.dir + "/" + task.annotation;
    {
      std::lock_guard<std::mutex> lock(*task_locks_.at(id));
      const Status s = WriteFileAtomically(path, FormatLabelMe(*doc));
      if (!s.ok()) return SendError(res, 500, s.ToString());
    }
    res.set_content(
        json{{"saved", task.annotation}, {"shapes", doc->shapes.size()}}.dump(),
        "application/json");
  };
  svr.Put(R"(/api/annotation/(.*))", save);
  svr.Post(R"(/api/annotation/(.*))", save);

  svr.Get(R"(/bundle/(.*))", [this](const httplib::Request& req,
                                    httplib::Response& res) {
    std::string file;
    const int code = ResolveBundlePath(bundle_.dir, req.matches[1], &file);
    if (code != 200) {
      return SendError(res, code,
                       code == 403   ? "path leads outside the bundle"
                       : code == 400 ? "bad path"
                                     : "not found");
    }
    std::string data;
    if (!ReadFile(file, &data)) return SendError(res, 404, "not found");
    res.set_content(data, MimeType(file));
  });
}

Status AnnotateServer::Bind() {
  if (options_.port == 0) {
    port_ = server_->bind_to_any_port(options_.host);
  } else {
    port_ = server_->bind_to_port(options_.host, options_.port) ? options_.port
                                                                : -1;
  }
  if (port_ < 0) {
    return FailedPreconditionError(
        "cannot listen on " + options_.host + ":" +
        std::to_string(options_.port) +
        " (port in use or host not local; try --port 0 for a free port)");
  }
  return Status::Ok();
}

Status AnnotateServer::Run() {
  if (port_ < 0) return FailedPreconditionError("Run() before Bind()");
  if (!server_->listen_after_bind()) {
    return InternalError("the HTTP server stopped with an error");
  }
  return Status::Ok();
}

void AnnotateServer::Stop() {
  if (server_) server_->stop();
}

}  // namespace rir::annotate
