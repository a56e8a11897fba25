#pragma once
// The run cache: side values of cacheable nodes (NodeContract::cacheable)
// stored on disk, so that a rerun of a graph (`rir run --resume`) reuses
// them instead of computing them again.
//
// Keys. Every node of a run has a key, the SHA-256 of
//   - its type and NodeContract::version, its on_error mode;
//   - its resolved params (exact values: doubles by their bits), except
//     output paths (OutputFile/OutputFolder): where a value is written does
//     not change it;
//   - for every input-path param, the canonical path and a fingerprint of
//     what is there (PathFingerprint);
//   - for every connected input port, the key of the producing node and
//     the producer's port.
// So a node's key covers everything upstream of it, and changing one param
// changes the keys of that node and of what depends on it only.
//
// Entries. One file per key, DIR/<key>.rirc: a header (magic, format
// version, body length, SHA-256 of the body) and a body holding the key,
// the node's type and name, its side values (port, type key, timestamp,
// the type's byte codec output: TypeInfo::encode) and the files of its
// OutputFile params. Written with WriteFileAtomically (temp file, fsync,
// rename): a killed write leaves no entry. An entry that does not read
// back (short, bad checksum, other key, a value its type's decoder
// refuses) is a warning and a recompute, never a failure.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

struct RunCacheOptions {
  std::string dir;     // "" = no cache (nothing read or written)
  bool reuse = false;  // reuse entries; otherwise only record new ones
  // One line per node ("cache: sfm reused 3f2a…") and warnings; null = none.
  std::FILE* log = nullptr;
};

struct CacheEntry {
  struct Value {
    std::string port, type_key;
    double timestamp_s = 0;
    std::string bytes;  // TypeInfo::encode
  };
  struct File {
    std::string param;     // an OutputFile param of the node
    bool present = false;  // the node wrote the file
    std::string bytes;
  };
  std::string key, node_type, node_name;
  std::vector<Value> values;
  std::vector<File> files;
};

// Bytes of an entry file and back. DecodeCacheEntry checks magic, format
// version, length and checksum; `source` names the file in errors.
std::string EncodeCacheEntry(const CacheEntry& entry);
StatusOr<CacheEntry> DecodeCacheEntry(std::string_view bytes,
                                      const std::string& source);

class RunCacheStore {
 public:
  explicit RunCacheStore(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }
  std::string EntryPath(const std::string& key) const;
  // kNotFound when there is no entry; kInvalidArgument naming the file when
  // it exists but does not read back as the entry of `key`.
  StatusOr<CacheEntry> Read(const std::string& key) const;
  Status Write(const CacheEntry& entry) const;

 private:
  std::string dir_;
};

// Lower-case hex SHA-256 of `bytes` (OpenSSL).
std::string Sha256Hex(std::string_view bytes);

// What a node reads at `path`, as text for a key: for a file its size and
// modification time (ns); for a folder the same for every file below it
// (relative names, sorted); "missing" when nothing is there. Size and
// mtime, not contents: hashing a dataset of many GB would cost minutes per
// run, while every tool that rewrites a file changes its mtime (a copy that
// keeps mtimes and sizes, such as `cp -a` or rsync, is the same data).
std::string PathFingerprint(const std::string& path);

// Removes the temp files WriteFileAtomically leaves when its process is
// killed mid-write ("<name>.tmp.<pid>.<n>" of a pid that is not running)
// in `path` (a folder: recursively; a file: its folder, not recursively).
// Returns how many went. A resumed run calls it on its outputs and cache, so
// a kill leaves nothing half-written behind once the run is resumed.
int64_t RemoveDeadTempFiles(const std::string& path, bool folder);

}  // namespace rir
