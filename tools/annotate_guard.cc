// The annotator server's request guards (annotate_guard.h).

#include "tools/annotate_guard.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

// Last: <httplib.h> brings in <resolv.h>, whose `_res` macro breaks Eigen
// headers included after it.
#include <httplib.h>

namespace rir::annotate {
namespace fs = std::filesystem;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return s;
}

// IPv6 addresses are written in brackets in Host and Origin.
std::string Bracketed(const std::string& name) {
  if (name.find(':') == std::string::npos || name.front() == '[') return name;
  return "[" + name + "]";
}

// Splits "name:port", "[v6]:port" or "name" into a lower-case name and a
// port (-1 when absent). False when malformed.
bool SplitHostPort(const std::string& text, std::string* name, int* port) {
  std::string rest;
  if (!text.empty() && text.front() == '[') {
    const size_t close = text.find(']');
    if (close == std::string::npos) return false;
    *name = Lower(text.substr(0, close + 1));
    rest = text.substr(close + 1);
  } else {
    const size_t colon = text.find(':');
    *name = Lower(text.substr(0, colon));
    if (colon != std::string::npos) rest = text.substr(colon);
  }
  if (name->empty()) return false;
  *port = -1;
  if (rest.empty()) return true;
  if (rest[0] != ':' || rest.size() < 2 || rest.size() > 6) return false;
  for (size_t i = 1; i < rest.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(rest[i]))) return false;
  }
  *port = std::stoi(rest.substr(1));
  return true;
}

std::string Names(const HostPolicy& policy) {
  std::string out;
  for (const std::string& n : policy.names) {
    out += (out.empty() ? "" : ", ") + n + ":" + std::to_string(policy.port);
  }
  return out;
}

}  // namespace

HostPolicy MakeHostPolicy(const std::string& bind_host, int port,
                          const std::vector<std::string>& extra) {
  HostPolicy p;
  p.port = port;
  const std::string bound = Lower(bind_host);
  const bool wildcard = bound.empty() || bound == "0.0.0.0" || bound == "::";
  if (wildcard || bound == "127.0.0.1" || bound == "localhost" ||
      bound == "::1" || bound == "[::1]") {
    p.names = {"127.0.0.1", "localhost", "[::1]"};
  }
  if (!bound.empty()) p.names.push_back(Bracketed(bound));
  for (const std::string& e : extra) p.names.push_back(Bracketed(Lower(e)));
  std::sort(p.names.begin(), p.names.end());
  p.names.erase(std::unique(p.names.begin(), p.names.end()), p.names.end());
  return p;
}

bool HostAllowed(const HostPolicy& policy, const std::string& host,
                 const std::string& local_addr) {
  std::string name;
  int port = -1;
  if (!SplitHostPort(host, &name, &port)) return false;
  if (port != policy.port && !(port == -1 && policy.port == 80)) return false;
  if (!local_addr.empty() && name == Lower(Bracketed(local_addr))) return true;
  return std::find(policy.names.begin(), policy.names.end(), name) !=
         policy.names.end();
}

bool OriginAllowed(const HostPolicy& policy, const std::string& origin,
                   const std::string& local_addr) {
  const std::string scheme = "http://";
  if (Lower(origin.substr(0, scheme.size())) != scheme) return false;
  const std::string rest = origin.substr(scheme.size());
  return HostAllowed(policy, rest.substr(0, rest.find('/')), local_addr);
}

StatusOr<std::string> NewSessionToken() {
  unsigned char bytes[16];
  std::ifstream in("/dev/urandom", std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(bytes), sizeof(bytes))) {
    return InternalError("cannot read /dev/urandom for the session token");
  }
  static const char kHex[] = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  return token;
}

bool TokenMatches(const std::string& given, const std::string& token) {
  if (given.size() != token.size() || token.empty()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < token.size(); ++i) diff |= given[i] ^ token[i];
  return diff == 0;
}

void Refuse(httplib::Response& res, int status, const std::string& message) {
  // A content provider that fails after writing the whole answer is how
  // httplib 0.11 is told to close the connection from a handler.
  auto body =
      std::make_shared<std::string>(nlohmann::json{{"error", message}}.dump());
  res.status = status;
  res.set_header("Connection", "close");
  res.set_content_provider(
      body->size(), "application/json",
      [body](size_t offset, size_t length, httplib::DataSink& sink) {
        sink.write(body->data() + offset, length);
        return false;
      });
}

bool RequestGuard::Check(const httplib::Request& req,
                         httplib::Response& res) const {
  const std::string host = req.get_header_value("Host");
  if (!HostAllowed(hosts, host, req.local_addr)) {
    Refuse(res, 403,
           (host.empty() ? std::string("request without a Host header")
                         : "Host '" + host + "' is not a name of this server") +
               " (it answers to " + Names(hosts) +
               "); add a name with `rir annotate serve --allow-host NAME`");
    return false;
  }
  const std::string& m = req.method;
  if (m != "POST" && m != "PUT" && m != "PATCH" && m != "DELETE" &&
      m != "PRI") {
    return true;  // no body: nothing changes
  }
  if ((m != "PUT" && m != "POST") || req.path.rfind(save_prefix, 0) != 0) {
    Refuse(res, 405, "only PUT or POST " + save_prefix + "<id> take a body");
    return false;
  }
  const bool has_origin = req.has_header("Origin");
  const std::string origin =
      req.get_header_value(has_origin ? "Origin" : "Referer");
  if ((has_origin || !origin.empty()) &&
      !OriginAllowed(hosts, origin, req.local_addr)) {
    Refuse(res, 403,
           std::string("cross-site save refused: ") +
               (has_origin ? "Origin" : "Referer") + " '" + origin +
               "' is not this server");
    return false;
  }
  if (!TokenMatches(req.get_header_value(kTokenHeader), token)) {
    Refuse(res, 403,
           std::string("save without this session's token (header ") +
               kTokenHeader + "); reload the annotator page");
    return false;
  }
  if (req.has_header("Content-Length")) {
    const std::string len = req.get_header_value("Content-Length");
    if (len.empty() || len.size() > 19 ||
        len.find_first_not_of("0123456789") != std::string::npos) {
      Refuse(res, 400, "bad Content-Length '" + len + "'");
      return false;
    }
    if (std::stoull(len) > max_body_bytes) {
      Refuse(res, 413,
             "request body of " + len + " bytes is above the limit of " +
                 std::to_string(max_body_bytes) + " bytes (--max-body-mb)");
      return false;
    }
  }
  return true;
}

namespace {

// 400 for "..", absolute paths, backslashes and NUL, after URL decoding.
bool BadSyntax(const std::string& rel) {
  if (rel.empty() || rel[0] == '/' || rel.find('\\') != std::string::npos ||
      rel.find('\0') != std::string::npos) {
    return true;
  }
  for (const auto& part : fs::path(rel)) {
    if (part == "..") return true;
  }
  return false;
}

// Resolves `rel` (through every symlink) below the bundle: 200, 403 when
// the result lies outside, 404 when it or the bundle is missing.
int ResolveInside(const std::string& bundle_dir, const fs::path& rel,
                  fs::path* resolved) {
  std::error_code ec;
  const fs::path root = fs::canonical(bundle_dir, ec);
  if (ec) return 404;
  *resolved = fs::canonical(root / rel, ec);
  if (ec) return 404;
  // Inside the root means: root's components are a prefix of resolved's.
  auto r = root.begin(), p = resolved->begin();
  for (; r != root.end(); ++r, ++p) {
    if (p == resolved->end() || *p != *r) return 403;
  }
  return 200;
}

}  // namespace

int ResolveBundlePath(const std::string& bundle_dir, const std::string& rel,
                      std::string* file) {
  if (BadSyntax(rel)) return 400;
  fs::path resolved;
  const int code = ResolveInside(bundle_dir, rel, &resolved);
  if (code != 200) return code;
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec)) return 404;
  *file = resolved.string();
  return 200;
}

int ResolveBundleWritePath(const std::string& bundle_dir,
                           const std::string& rel, std::string* file) {
  if (BadSyntax(rel)) return 400;
  const fs::path path(rel);
  fs::path dir;
  const int code = ResolveInside(bundle_dir, path.parent_path() / ".", &dir);
  if (code != 200) return code;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 404;
  const fs::path target = dir / path.filename();
  if (fs::is_symlink(fs::symlink_status(target, ec))) return 403;
  *file = target.string();
  return 200;
}

std::string PathRefusal(int status, const std::string& rel, bool write) {
  if (status == 400) return "bad path '" + rel + "'";
  if (status == 403 && write) {
    return rel +
           " is a symbolic link or lies outside the bundle: a save never "
           "writes through a link nor replaces one";
  }
  if (status == 403) {
    return rel +
           " leads outside the bundle (a symbolic link?): the server reads "
           "only files inside it";
  }
  return "not found: " + rel;
}

}  // namespace rir::annotate
