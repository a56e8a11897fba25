#include "engine/runtime/run_cache.h"

#include <openssl/evp.h>
#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "engine/runtime/byte_codec.h"
#include "engine/runtime/report.h"

namespace rir {

namespace {

namespace fs = std::filesystem;

constexpr char kMagic[] = "RIRCACHE";  // 8 bytes
constexpr uint32_t kFormatVersion = 1;
constexpr size_t kDigestBytes = 32;

std::string Sha256(std::string_view bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &size, EVP_sha256(),
                 nullptr) != 1) {
    return std::string();
  }
  return std::string(reinterpret_cast<const char*>(md), size);
}

int64_t MtimeNs(const fs::file_time_type& t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             t.time_since_epoch())
      .count();
}

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  const std::string md = Sha256(bytes);
  static const char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(md.size() * 2);
  for (unsigned char c : md) {
    hex.push_back(kHex[c >> 4]);
    hex.push_back(kHex[c & 15]);
  }
  return hex;
}

std::string PathFingerprint(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return "missing\n";
  if (!fs::is_directory(status)) {
    const uintmax_t size = fs::file_size(path, ec);
    const auto mtime = fs::last_write_time(path, ec);
    std::ostringstream out;
    out << "file " << size << " " << (ec ? 0 : MtimeNs(mtime)) << "\n";
    return out.str();
  }
  std::vector<std::string> lines;
  fs::recursive_directory_iterator it(
      path, fs::directory_options::follow_directory_symlink, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code fec;
    if (!it->is_regular_file(fec)) continue;
    const uintmax_t size = it->file_size(fec);
    const auto mtime = it->last_write_time(fec);
    std::ostringstream line;
    line << fs::relative(it->path(), path, fec).generic_string() << " " << size
         << " " << (fec ? 0 : MtimeNs(mtime)) << "\n";
    lines.push_back(line.str());
  }
  if (ec) lines.push_back("error " + ec.message() + "\n");
  std::sort(lines.begin(), lines.end());
  std::string text = "folder\n";
  for (const std::string& l : lines) text += l;
  return text;
}

namespace {

// "<name>.tmp.<pid>.<n>" with a pid that no longer runs.
bool IsDeadTempFile(const std::string& name) {
  const size_t dot = name.rfind('.');
  if (dot == std::string::npos || dot + 1 == name.size()) return false;
  const size_t pid_dot = name.rfind('.', dot - 1);
  if (pid_dot == std::string::npos || pid_dot < 4 ||
      name.compare(pid_dot - 4, 4, ".tmp") != 0) {
    return false;
  }
  const std::string pid = name.substr(pid_dot + 1, dot - pid_dot - 1);
  const std::string n = name.substr(dot + 1);
  auto digits = [](const std::string& t) {
    return !t.empty() && t.size() < 12 &&
           std::all_of(t.begin(), t.end(),
                       [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(pid) || !digits(n)) return false;
  return ::kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH;
}

}  // namespace

int64_t RemoveDeadTempFiles(const std::string& path, bool folder) {
  if (path.empty()) return 0;
  std::error_code ec;
  const fs::path dir = folder ? fs::path(path) : fs::path(path).parent_path();
  if (!fs::is_directory(dir.empty() ? fs::path(".") : dir, ec)) return 0;
  std::vector<fs::path> dead;
  auto consider = [&dead](const fs::directory_entry& e) {
    std::error_code fec;
    if (e.is_regular_file(fec) &&
        IsDeadTempFile(e.path().filename().string())) {
      dead.push_back(e.path());
    }
  };
  if (folder) {
    fs::recursive_directory_iterator it(dir, ec);
    for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      consider(*it);
    }
  } else {
    fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec);
    for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
      consider(*it);
    }
  }
  int64_t removed = 0;
  for (const fs::path& p : dead) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

std::string EncodeCacheEntry(const CacheEntry& entry) {
  ByteWriter body;
  body.Str(entry.key);
  body.Str(entry.node_type);
  body.Str(entry.node_name);
  body.U64(entry.values.size());
  for (const CacheEntry::Value& v : entry.values) {
    body.Str(v.port);
    body.Str(v.type_key);
    body.F64(v.timestamp_s);
    body.Str(v.bytes);
  }
  body.U64(entry.files.size());
  for (const CacheEntry::File& f : entry.files) {
    body.Str(f.param);
    body.Bool(f.present);
    body.Str(f.bytes);
  }
  ByteWriter out;
  out.Raw(kMagic, 8);
  out.U32(kFormatVersion);
  out.U64(body.bytes().size());
  const std::string digest = Sha256(body.bytes());
  out.Raw(digest.data(), digest.size());
  out.Raw(body.bytes().data(), body.bytes().size());
  return out.Take();
}

StatusOr<CacheEntry> DecodeCacheEntry(std::string_view bytes,
                                      const std::string& source) {
  auto bad = [&source](const std::string& what) {
    return InvalidArgumentError(source +
                                ": not a valid run-cache entry: " + what);
  };
  ByteReader r(bytes);
  char magic[8];
  if (!r.Raw(magic, 8) || std::string_view(magic, 8) != kMagic) {
    return bad("wrong magic");
  }
  const uint32_t version = r.U32();
  if (!r.ok() || version != kFormatVersion) {
    return bad("format version " + std::to_string(version) + ", expected " +
               std::to_string(kFormatVersion));
  }
  const uint64_t size = r.U64();
  char digest[kDigestBytes];
  if (!r.Raw(digest, kDigestBytes) || size != r.Remaining()) {
    return bad("truncated or trailing bytes");
  }
  const std::string_view body = bytes.substr(bytes.size() - size);
  if (Sha256(body) != std::string_view(digest, kDigestBytes)) {
    return bad("checksum mismatch");
  }
  ByteReader b(body);
  CacheEntry entry;
  entry.key = b.Str();
  entry.node_type = b.Str();
  entry.node_name = b.Str();
  entry.values.resize(b.Count(8 * 4));
  for (CacheEntry::Value& v : entry.values) {
    v.port = b.Str();
    v.type_key = b.Str();
    v.timestamp_s = b.F64();
    v.bytes = b.Str();
  }
  entry.files.resize(b.Count(8 * 2 + 1));
  for (CacheEntry::File& f : entry.files) {
    f.param = b.Str();
    f.present = b.Bool();
    f.bytes = b.Str();
  }
  if (!b.AtEnd()) return bad("garbled body");
  return entry;
}

std::string RunCacheStore::EntryPath(const std::string& key) const {
  return (fs::path(dir_) / (key + ".rirc")).string();
}

StatusOr<CacheEntry> RunCacheStore::Read(const std::string& key) const {
  const std::string path = EntryPath(key);
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("no run-cache entry " + path);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return InvalidArgumentError(path + ": read error");
  RIR_ASSIGN_OR_RETURN(CacheEntry entry, DecodeCacheEntry(buffer.str(), path));
  if (entry.key != key) {
    return InvalidArgumentError(path + ": holds the entry of key " + entry.key);
  }
  return entry;
}

Status RunCacheStore::Write(const CacheEntry& entry) const {
  return WriteFileAtomically(EntryPath(entry.key), EncodeCacheEntry(entry));
}

}  // namespace rir
