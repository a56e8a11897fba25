#include "engine/runtime/report.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <system_error>

namespace rir {

std::string RunReport::ToJson() const {
  nlohmann::json nodes_json = nlohmann::json::array();
  for (const NodeStats& n : nodes) {
    nodes_json.push_back({{"name", n.name},
                          {"type", n.type},
                          {"calls", n.calls},
                          {"total_s", n.total_s},
                          {"median_s", n.median_s},
                          {"p95_s", n.p95_s},
                          {"max_s", n.max_s},
                          {"packets_in", n.packets_in},
                          {"packets_out", n.packets_out},
                          {"dropped_ticks", n.dropped_ticks},
                          {"counters", n.counters}});
    if (!n.status.empty()) {
      nlohmann::json status = nlohmann::json::array();
      for (const NodeStatusEntry& e : n.status) {
        status.push_back({{"at_s", e.at_s}, {"text", e.text}});
      }
      nodes_json.back()["status"] = std::move(status);
      if (n.status_dropped > 0) {
        nodes_json.back()["status_dropped"] = n.status_dropped;
      }
    }
    if (!n.cache.empty()) {
      nodes_json.back()["cache"] = n.cache;
      nodes_json.back()["cache_key"] = n.cache_key;
      if (!n.cache_note.empty()) nodes_json.back()["cache_note"] = n.cache_note;
    }
  }
  nlohmann::json doc = {{"graph", graph_name},
                        {"graph_file", graph_file},
                        {"status", status},
                        {"wall_s", wall_s},
                        {"peak_rss_bytes", peak_rss_bytes},
                        {"threads", threads},
                        {"ticks", ticks},
                        {"args", args},
                        {"params", params},
                        {"nodes", std::move(nodes_json)}};
  // dump(2) keeps reports readable and diffable; the replace handler keeps
  // a node's non-UTF-8 message from aborting the whole report.
  return doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) +
         "\n";
}

namespace {

std::string FormatSeconds(double s) {
  char buf[32];
  if (s >= 1.0) {
    std::snprintf(buf, sizeof(buf), "%.2f s", s);
  } else if (s >= 1e-3) {
    std::snprintf(buf, sizeof(buf), "%.2f ms", s * 1e3);
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f us", s * 1e6);
  }
  return buf;
}

}  // namespace

std::string RunReport::TimingTable() const {
  size_t name_w = 4;
  for (const NodeStats& n : nodes) name_w = std::max(name_w, n.name.size());
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-*s %8s %10s %10s %10s %10s %8s\n",
                static_cast<int>(name_w), "node", "calls", "total", "median",
                "p95", "max", "dropped");
  out += line;
  for (const NodeStats& n : nodes) {
    std::snprintf(
        line, sizeof(line), "%-*s %8lld %10s %10s %10s %10s %8lld\n",
        static_cast<int>(name_w), n.name.c_str(),
        static_cast<long long>(n.calls), FormatSeconds(n.total_s).c_str(),
        FormatSeconds(n.median_s).c_str(), FormatSeconds(n.p95_s).c_str(),
        FormatSeconds(n.max_s).c_str(),
        static_cast<long long>(n.dropped_ticks));
    out += line;
  }
  std::snprintf(line, sizeof(line),
                "%lld ticks in %s on %d threads, peak RSS %.1f MiB: %s\n",
                static_cast<long long>(ticks), FormatSeconds(wall_s).c_str(),
                threads, peak_rss_bytes / (1024.0 * 1024.0), status.c_str());
  out += line;
  return out;
}

Status RunReport::WriteJson(const std::string& path) const {
  Status status = WriteFileAtomically(path, ToJson());
  return status.ok() ? status : status.WithContext("writing run report");
}

void FillTimings(const DurationStats& d, NodeStats* stats) {
  stats->calls = d.count();
  stats->total_s = d.total_s();
  stats->median_s = d.Median();
  stats->p95_s = d.P95();
  stats->max_s = d.max_s();
}

int64_t PeakRssBytes() {
  struct rusage usage;
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<int64_t>(usage.ru_maxrss) * 1024;  // Linux: KiB
}

namespace {

Status ErrnoError(const std::string& what, const std::string& path) {
  return InternalError(what + " " + path + ": " + std::strerror(errno));
}

}  // namespace

Status WriteFileAtomically(const std::string& path,
                           const std::string& contents) {
  namespace fs = std::filesystem;
  if (path.empty()) return InvalidArgumentError("empty output path");
  fs::path target(path);
  fs::path dir = target.parent_path();
  if (!dir.empty()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
      return InternalError("cannot create folder " + dir.string() + " for " +
                           path + ": " + ec.message());
    }
  }
  // Unique per process and call, in the same folder so rename is atomic.
  static std::atomic<uint64_t> counter{0};
  std::string temp = path + ".tmp." + std::to_string(::getpid()) + "." +
                     std::to_string(counter.fetch_add(1));
  // Exclusive: a file or symlink already at the temp name (a folder from
  // someone else can hold one) fails the write instead of being written
  // through and renamed into place.
  int fd = ::open(temp.c_str(),
                  O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return ErrnoError("cannot create", temp);
  const char* data = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      Status status = ErrnoError("cannot write", temp);
      ::close(fd);
      ::unlink(temp.c_str());
      return status;
    }
    data += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    Status status = ErrnoError("cannot flush", temp);
    ::close(fd);
    ::unlink(temp.c_str());
    return status;
  }
  if (::close(fd) != 0) {
    Status status = ErrnoError("cannot close", temp);
    ::unlink(temp.c_str());
    return status;
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    Status status = ErrnoError("cannot rename " + temp + " to", path);
    ::unlink(temp.c_str());
    return status;
  }
  return Status::Ok();
}

}  // namespace rir
