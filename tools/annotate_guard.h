#pragma once
// The request guards of the annotator's server (annotate_server.h): which
// Host and Origin a request may name, the per-session token that saves
// carry, refusals that close the connection, and where in the bundle a file
// may be read or written.
//
// Why each rule exists:
//  - Host: a page of attacker.com whose name is re-pointed to 127.0.0.1
//    (DNS rebinding) talks to this server as its own origin; its requests
//    carry "Host: attacker.com", which no name of this server matches;
//  - Origin / Referer: a cross-site page can send a request but not forge
//    these headers, so a save from a foreign origin is refused;
//  - token: only the page this server served knows it, so a save needs the
//    page, not just the address (a cross-site page cannot read the page).

#include <cstddef>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace rir::annotate {

// The header that carries the session token on state-changing requests.
inline constexpr const char* kTokenHeader = "X-Rir-Token";
// What the served page holds in place of the token (index.html's <meta>).
inline constexpr const char* kTokenPlaceholder = "@RIR_SESSION_TOKEN@";

// The host names this server answers to, and its port.
struct HostPolicy {
  int port = 0;
  std::vector<std::string> names;  // lower case; IPv6 addresses in brackets
};

// The names of a server listening on `bind_host`:`port`: the bound host;
// for a loopback bind (127.0.0.1, localhost, ::1) all three loopback names;
// plus `extra` (--allow-host; a name or an IP address, no port).
HostPolicy MakeHostPolicy(const std::string& bind_host, int port,
                          const std::vector<std::string>& extra);

// Whether a Host header value ("name:port", "[v6]:port", "name" for port
// 80) names this server. `local_addr` is the address the connection came
// in on: its IP literal is always accepted (a rebinding attack needs a name).
bool HostAllowed(const HostPolicy& policy, const std::string& host,
                 const std::string& local_addr);

// Whether an Origin ("http://host:port") or a Referer ("http://host:port/..")
// is this server.
bool OriginAllowed(const HostPolicy& policy, const std::string& origin,
                   const std::string& local_addr);

// 128 random bits from /dev/urandom as 32 hex digits.
StatusOr<std::string> NewSessionToken();

// Compares in time independent of where the strings differ.
bool TokenMatches(const std::string& given, const std::string& token);

// Answers `status` with {"error": message} and closes the connection after
// the answer: the request's body is left unread, and reading on would take
// its bytes for the next request (and buffer them).
void Refuse(httplib::Response& res, int status, const std::string& message);

// The checks every request passes before routing, so before any body byte
// is read. Returns false after filling `res` with a refusal:
//  - 403 when Host is not a name of this server;
//  - 405 for a request with a body other than PUT/POST `save_prefix`<id>;
//  - 403 for such a save whose Origin (or Referer, when there is no Origin)
//    is foreign, or whose token is missing or wrong;
//  - 413 when its Content-Length is above `max_body_bytes`.
struct RequestGuard {
  HostPolicy hosts;
  std::string token;
  size_t max_body_bytes = 0;
  std::string save_prefix = "/api/annotation/";

  bool Check(const httplib::Request& req, httplib::Response& res) const;
};

// Maps a URL path below the bundle ("tasks/a.png") to a file inside
// `bundle_dir`. 400 for syntactically bad paths ("..", absolute, "\",
// NUL), 403 when the resolved file lies outside the bundle (symlink), 404
// when missing or not a regular file. Returns the HTTP status; on 200 sets
// *file.
int ResolveBundlePath(const std::string& bundle_dir, const std::string& rel,
                      std::string* file);

// Where a save of `rel` goes: its folder resolved inside the bundle. 400 as
// above; 403 when the folder lies outside the bundle or `rel` is a symbolic
// link (a save never writes through a link, nor replaces one); 404 when the
// folder is missing. Returns the HTTP status; on 200 sets *file.
int ResolveBundleWritePath(const std::string& bundle_dir,
                           const std::string& rel, std::string* file);

// The message of a ResolveBundlePath (or, with `write`,
// ResolveBundleWritePath) status for `rel`.
std::string PathRefusal(int status, const std::string& rel, bool write = false);

}  // namespace rir::annotate
