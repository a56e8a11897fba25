// The annotator's HTTP server (annotate_server.h).

#include "tools/annotate_server.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/runtime/report.h"
#include "engine/vision/io/labelme.h"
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
  RIR_ASSIGN_OR_RETURN(s->guard_.token, NewSessionToken());
  s->guard_.max_body_bytes = options.max_body_bytes;
  RIR_RETURN_IF_ERROR(s->SetUpRoutes());
  return s;
}

Status AnnotateServer::SetUpRoutes() {
  httplib::Server& svr = *server_;
  // Before routing, so before any body byte is read.
  svr.set_pre_routing_handler([this](const httplib::Request& req,
                                     httplib::Response& res) {
    return guard_.Check(req, res) ? httplib::Server::HandlerResponse::Unhandled
                                  : httplib::Server::HandlerResponse::Handled;
  });
  for (const Asset& a : kAnnotatorAssets) {
    const std::string name = a.name;
    std::string content(reinterpret_cast<const char*>(a.data), a.size);
    if (name == "index.html") {
      const size_t at = content.find(kTokenPlaceholder);
      if (at == std::string::npos) {
        return InternalError("the embedded index.html has no " +
                             std::string(kTokenPlaceholder));
      }
      content.replace(at, std::string(kTokenPlaceholder).size(), guard_.token);
    }
    const std::string mime = a.mime;
    svr.Get(name == "index.html" ? "/" : "/" + name,
            [content, mime](const httplib::Request&, httplib::Response& res) {
              res.set_content(content, mime.c_str());
              res.set_header("Cache-Control", "no-store");
            });
  }
  svr.Get("/api/tasks", [this](const httplib::Request&,
                               httplib::Response& res) { GetTasks(res); });
  svr.Get(R"(/api/annotation/(.*))",
          [this](const httplib::Request& req, httplib::Response& res) {
            GetAnnotation(req.matches[1], res);
          });
  auto save = [this](const httplib::Request& req, httplib::Response& res,
                     const httplib::ContentReader& reader) {
    Save(req, res, reader);
  };
  svr.Put(R"(/api/annotation/(.*))", save);
  svr.Post(R"(/api/annotation/(.*))", save);

  svr.Get(R"(/bundle/(.*))",
          [this](const httplib::Request& req, httplib::Response& res) {
            const std::string rel = req.matches[1];
            std::string file, data;
            const int code = ResolveBundlePath(bundle_.dir, rel, &file);
            if (code != 200)
              return SendError(res, code, PathRefusal(code, rel));
            if (!ReadFile(file, &data)) return SendError(res, 404, "not found");
            res.set_content(data, MimeType(file));
          });
  return Status::Ok();
}

void AnnotateServer::GetTasks(httplib::Response& res) const {
  json tasks = json::array();
  int done = 0;
  std::set<std::string> categories(bundle_.categories.begin(),
                                   bundle_.categories.end());
  json extra = json::array();  // labels typed by annotators, in use
  for (const Task& t : bundle_.tasks) {
    json task = {{"id", t.id},         {"camera", t.camera},
                 {"tick", t.tick},     {"width", t.width},
                 {"height", t.height}, {"image_url", "/bundle/" + t.image}};
    std::string path;
    const int code = ResolveBundlePath(bundle_.dir, t.annotation, &path);
    // A missing file is a task not started; one that leads outside is
    // reported, never read.
    const int shapes = code == 200 ? CountShapes(path) : -1;
    if (code != 200 && code != 404) {
      task["error"] = PathRefusal(code, t.annotation);
    }
    if (shapes > 0) {
      ++done;
      auto doc = ReadLabelMe(path);
      if (doc.ok()) {
        for (const LabelMeShape& s : doc->shapes) {
          if (categories.insert(s.label).second) extra.push_back(s.label);
        }
      }
    }
    task["shapes"] = std::max(shapes, 0);
    task["done"] = shapes > 0;
    tasks.push_back(task);
  }
  json body = {{"tasks", tasks},
               {"categories", bundle_.categories},
               {"new_categories", extra},
               {"done", done},
               {"total", bundle_.tasks.size()}};
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void AnnotateServer::GetAnnotation(const std::string& id,
                                   httplib::Response& res) const {
  if (!IsValidTaskId(id)) return SendError(res, 400, "bad task id");
  auto it = tasks_by_id_.find(id);
  if (it == tasks_by_id_.end()) {
    return SendError(res, 404, "no task '" + id + "'");
  }
  const Task& task = *it->second;
  std::string path, text;
  const int code = ResolveBundlePath(bundle_.dir, task.annotation, &path);
  if (code != 200 && code != 404) {
    return SendError(res, code, PathRefusal(code, task.annotation));
  }
  if (code == 404 || !ReadFile(path, &text)) {
    text = EmptyLabelMe(task);  // deleted by hand: start over
  }
  res.set_header("Cache-Control", "no-store");
  res.set_content(text, "application/json");
}

void AnnotateServer::Save(const httplib::Request& req, httplib::Response& res,
                          const httplib::ContentReader& reader) {
  // Refusals before the body is read close the connection (Refuse).
  const std::string id = req.matches[1];
  if (!IsValidTaskId(id)) return Refuse(res, 400, "bad task id");
  auto it = tasks_by_id_.find(id);
  if (it == tasks_by_id_.end()) {
    return Refuse(res, 404, "no task '" + id + "'");
  }
  const std::string type = req.get_header_value("Content-Type");
  if (type.rfind("application/json", 0) != 0) {
    return Refuse(res, 415, "saves must be Content-Type application/json");
  }
  // The limit counts the bytes httplib hands over: after chunked transfer
  // decoding and gzip / br decompression.
  std::string body;
  bool too_big = false;
  const bool complete = reader([&](const char* data, size_t n) {
    if (body.size() + n > options_.max_body_bytes) {
      too_big = true;
      return false;
    }
    body.append(data, n);
    return true;
  });
  if (too_big || res.status == 413) {
    return Refuse(res, 413,
                  "request body is above the limit of " +
                      std::to_string(options_.max_body_bytes) +
                      " bytes (--max-body-mb)");
  }
  if (!complete) return Refuse(res, 400, "incomplete or malformed body");
  const Task& task = *it->second;
  LabelMeExpectation expect;
  expect.image_name = fs::path(task.image).filename().string();
  expect.width = task.width;
  expect.height = task.height;
  StatusOr<LabelMeDocument> doc =
      ParseLabelMe(body, task.annotation + " (upload)", expect);
  if (!doc.ok()) return SendError(res, 400, doc.status().ToString());
  std::string path;
  const int code = ResolveBundleWritePath(bundle_.dir, task.annotation, &path);
  if (code != 200) {
    return SendError(res, code, PathRefusal(code, task.annotation, true));
  }
  {
    std::lock_guard<std::mutex> lock(*task_locks_.at(id));
    const Status s = WriteFileAtomically(path, FormatLabelMe(*doc));
    if (!s.ok()) return SendError(res, 500, s.ToString());
  }
  res.set_content(
      json{{"saved", task.annotation}, {"shapes", doc->shapes.size()}}.dump(),
      "application/json");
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
  guard_.hosts = MakeHostPolicy(options_.host, port_, options_.allowed_hosts);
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
