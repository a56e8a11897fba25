// Writing and loading the background model: background.bt (octomap's own
// binary format) and background_labels.bin (the side table; layout in
// plugins/background/README.md). The label file records the size and
// FNV-1a hash of the .bt written with it: octomap's reader does not check
// its input (a truncated .bt reads uninitialised bytes), so the loader
// checks the pair before handing the tree to it.

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/runtime/report.h"
#include "engine/vision/place/background_internal.h"

namespace rir {
namespace {

constexpr char kMagic[8] = {'R', 'I', 'R', 'B', 'G', 'L', 'B', 'L'};
constexpr uint32_t kVersion = 2;
constexpr size_t kRecordBytes = 36;

uint64_t Fnv1a64(const std::string& bytes) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Little-endian writer and bounds-checked reader.
class Out {
 public:
  template <typename T>
  void Put(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (!IsLittleEndian()) std::reverse(b, b + sizeof(T));
    s_.append(reinterpret_cast<const char*>(b), sizeof(T));
  }
  void PutString(const std::string& v) {
    Put<uint32_t>(static_cast<uint32_t>(v.size()));
    s_ += v;
  }
  void PutBytes(const char* p, size_t n) { s_.append(p, n); }
  const std::string& str() const { return s_; }
  static bool IsLittleEndian() {
    const uint16_t one = 1;
    uint8_t b;
    std::memcpy(&b, &one, 1);
    return b == 1;
  }

 private:
  std::string s_;
};

class In {
 public:
  In(const std::string& s, const std::string& path) : s_(s), path_(path) {}
  template <typename T>
  Status Get(T* v, const char* what) {
    if (s_.size() - pos_ < sizeof(T)) return Truncated(what);
    uint8_t b[sizeof(T)];
    std::memcpy(b, s_.data() + pos_, sizeof(T));
    if (!Out::IsLittleEndian()) std::reverse(b, b + sizeof(T));
    std::memcpy(v, b, sizeof(T));
    pos_ += sizeof(T);
    return Status::Ok();
  }
  Status GetString(std::string* v, const char* what) {
    uint32_t n = 0;
    RIR_RETURN_IF_ERROR(Get(&n, what));
    if (s_.size() - pos_ < n) return Truncated(what);
    v->assign(s_.data() + pos_, n);
    pos_ += n;
    return Status::Ok();
  }
  size_t remaining() const { return s_.size() - pos_; }
  const char* here() const { return s_.data() + pos_; }
  void Skip(size_t n) { pos_ += n; }
  Status Truncated(const char* what) const {
    return DataLossError(path_ + ": truncated (" + std::to_string(s_.size()) +
                         " bytes; ends in " + what + ")");
  }

 private:
  const std::string& s_;
  const std::string& path_;
  size_t pos_ = 0;
};

StatusOr<std::string> ReadWhole(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return NotFoundError(path + ": no such file");
  }
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  if (!f.good() && !f.eof()) return DataLossError(path + ": cannot read");
  return s.str();
}

// The resolution in the text header of a .bt ("res R" before "data").
// The header of octomap's binary format ("# Octomap OcTree binary file",
// then "id", "size", "res" lines and "data"): read here rather than by
// octomap's readBinary, which prints a debug line on stderr for every read.
struct BtHeader {
  double resolution_m = 0;
  uint64_t nodes = 0;      // the tree's size() when written
  size_t data_offset = 0;  // of the node data after the "data" line
};

StatusOr<BtHeader> ReadBtHeader(const std::string& bt,
                                const std::string& path) {
  std::istringstream s(bt);
  std::string line;
  std::getline(s, line);
  if (line.rfind("# Octomap OcTree binary file", 0) != 0) {
    return DataLossError(path + ": not an octomap binary tree (first line '" +
                         line.substr(0, 40) + "')");
  }
  BtHeader h;
  bool has_size = false;
  std::string id;
  while (std::getline(s, line) && line != "data") {
    std::istringstream l(line);
    std::string token;
    l >> token;
    if (token == "res") l >> h.resolution_m;
    if (token == "id") l >> id;
    if (token == "size") has_size = static_cast<bool>(l >> h.nodes);
  }
  if (line != "data") return DataLossError(path + ": truncated header");
  if (id != "OcTree") {
    return InvalidArgumentError(path + ": tree type '" + id +
                                "', expected OcTree");
  }
  if (!(h.resolution_m > 0)) {
    return DataLossError(path + ": no resolution in header");
  }
  if (!has_size) return DataLossError(path + ": no size in header");
  h.data_offset = static_cast<size_t>(s.tellg());
  return h;
}

}  // namespace

Status BackgroundModel::Write(const std::string& bt_path,
                              const std::string& labels_path) const {
  std::ostringstream bt_stream;
  if (!impl_->tree.writeBinaryConst(bt_stream)) {
    return InternalError(bt_path + ": octomap could not serialise the tree");
  }
  const std::string bt = bt_stream.str();
  Out out;
  out.PutBytes(kMagic, sizeof(kMagic));
  out.Put<uint32_t>(kVersion);
  out.Put<double>(resolution_m());
  out.Put<uint64_t>(bt.size());
  out.Put<uint64_t>(Fnv1a64(bt));
  out.PutString(impl_->made_by);
  out.Put<uint32_t>(static_cast<uint32_t>(impl_->categories.size()));
  for (const std::string& c : impl_->categories) out.PutString(c);
  out.Put<uint64_t>(impl_->leaves.size());
  for (const BackgroundLeaf& l : impl_->leaves) {
    for (uint16_t k : l.key) out.Put<uint16_t>(k);
    out.Put<int32_t>(l.instance);
    out.Put<uint16_t>(l.category);
    for (int c = 0; c < 3; ++c) out.Put<uint8_t>(l.color_bgr[c]);
    out.Put<uint8_t>(0);
    out.Put<uint32_t>(l.hits);
    const Eigen::Vector3f offset =
        (l.surface_m - l.center_m) / static_cast<float>(resolution_m() / 2);
    for (int c = 0; c < 3; ++c) {
      out.Put<int8_t>(static_cast<int8_t>(std::lround(offset[c] * 127)));
    }
    for (int c = 0; c < 3; ++c) {
      out.Put<int8_t>(static_cast<int8_t>(std::lround(l.normal[c] * 127)));
    }
    out.Put<int32_t>(l.instance_behind);
    out.Put<uint16_t>(l.category_behind);
    for (int c = 0; c < 3; ++c) out.Put<uint8_t>(l.color_behind_bgr[c]);
    out.Put<uint8_t>(0);
  }
  RIR_RETURN_IF_ERROR(WriteFileAtomically(bt_path, bt));
  return WriteFileAtomically(labels_path, out.str());
}

StatusOr<BackgroundModel> LoadBackground(const std::string& bt_path,
                                         const std::string& labels_path) {
  RIR_ASSIGN_OR_RETURN(std::string labels, ReadWhole(labels_path));
  In in(labels, labels_path);
  if (labels.size() < sizeof(kMagic) ||
      std::memcmp(labels.data(), kMagic, sizeof(kMagic)) != 0) {
    return DataLossError(labels_path +
                         ": not a background label table (magic RIRBGLBL "
                         "missing)");
  }
  in.Skip(sizeof(kMagic));
  uint32_t version = 0;
  RIR_RETURN_IF_ERROR(in.Get(&version, "the version"));
  if (version != kVersion) {
    return InvalidArgumentError(
        labels_path + ": format version " + std::to_string(version) +
        ", this build reads version " + std::to_string(kVersion));
  }
  double resolution = 0;
  uint64_t bt_bytes = 0, bt_hash = 0;
  RIR_RETURN_IF_ERROR(in.Get(&resolution, "the resolution"));
  RIR_RETURN_IF_ERROR(in.Get(&bt_bytes, "the .bt size"));
  RIR_RETURN_IF_ERROR(in.Get(&bt_hash, "the .bt hash"));
  if (!(resolution >= 0.001 && resolution <= 1.0)) {
    return DataLossError(labels_path + ": resolution " +
                         std::to_string(resolution) + " m out of range");
  }
  auto impl = std::make_unique<BackgroundModel::Impl>(resolution);
  RIR_RETURN_IF_ERROR(in.GetString(&impl->made_by, "made_by"));
  uint32_t num_categories = 0;
  RIR_RETURN_IF_ERROR(in.Get(&num_categories, "the category count"));
  if (num_categories == 0 || num_categories > in.remaining() / 4) {
    return DataLossError(labels_path + ": category count " +
                         std::to_string(num_categories) + " impossible");
  }
  impl->categories.resize(num_categories);
  for (std::string& c : impl->categories) {
    RIR_RETURN_IF_ERROR(in.GetString(&c, "the category names"));
  }
  uint64_t count = 0;
  RIR_RETURN_IF_ERROR(in.Get(&count, "the record count"));
  if (in.remaining() != count * kRecordBytes) {
    return DataLossError(
        labels_path + ": " + std::to_string(count) + " records need " +
        std::to_string(count * kRecordBytes) + " bytes, the file has " +
        std::to_string(in.remaining()) +
        (in.remaining() < count * kRecordBytes ? " (truncated)"
                                               : " (trailing bytes)"));
  }
  impl->leaves.resize(count);
  for (BackgroundLeaf& l : impl->leaves) {
    uint8_t pad = 0;
    for (uint16_t& k : l.key) RIR_RETURN_IF_ERROR(in.Get(&k, "a record"));
    RIR_RETURN_IF_ERROR(in.Get(&l.instance, "a record"));
    RIR_RETURN_IF_ERROR(in.Get(&l.category, "a record"));
    for (int c = 0; c < 3; ++c) {
      RIR_RETURN_IF_ERROR(in.Get(&l.color_bgr[c], "a record"));
    }
    RIR_RETURN_IF_ERROR(in.Get(&pad, "a record"));
    RIR_RETURN_IF_ERROR(in.Get(&l.hits, "a record"));
    int8_t q[6];
    for (int8_t& v : q) RIR_RETURN_IF_ERROR(in.Get(&v, "a record"));
    RIR_RETURN_IF_ERROR(in.Get(&l.instance_behind, "a record"));
    RIR_RETURN_IF_ERROR(in.Get(&l.category_behind, "a record"));
    for (int c = 0; c < 3; ++c) {
      RIR_RETURN_IF_ERROR(in.Get(&l.color_behind_bgr[c], "a record"));
    }
    RIR_RETURN_IF_ERROR(in.Get(&pad, "a record"));
    for (const uint16_t category : {l.category, l.category_behind}) {
      if (category >= num_categories) {
        return DataLossError(labels_path + ": a record's category " +
                             std::to_string(category) + " is not among the " +
                             std::to_string(num_categories) + " categories");
      }
    }
    const octomap::point3d c =
        impl->tree.keyToCoord(octomap::OcTreeKey(l.key[0], l.key[1], l.key[2]));
    l.center_m = Eigen::Vector3f(c.x(), c.y(), c.z());
    const float half = static_cast<float>(resolution / 2);
    l.surface_m =
        l.center_m + Eigen::Vector3f(q[0], q[1], q[2]) / 127.0f * half;
    l.normal = Eigen::Vector3f(q[3], q[4], q[5]) / 127.0f;
  }

  RIR_ASSIGN_OR_RETURN(std::string bt, ReadWhole(bt_path));
  RIR_ASSIGN_OR_RETURN(const BtHeader header, ReadBtHeader(bt, bt_path));
  if (std::abs(header.resolution_m - resolution) > 1e-9) {
    return InvalidArgumentError(
        bt_path + ": resolution " + std::to_string(header.resolution_m) +
        " m, " + labels_path + " has " + std::to_string(resolution) +
        " m: the files are not a pair");
  }
  if (bt.size() != bt_bytes || Fnv1a64(bt) != bt_hash) {
    return DataLossError(
        bt_path + ": " + std::to_string(bt.size()) + " bytes, but " +
        labels_path + " was written with a .bt of " + std::to_string(bt_bytes) +
        " bytes" + (bt.size() == bt_bytes ? " and another content hash" : "") +
        " (truncated, changed, or not the pair of this label table)");
  }
  impl->tree.clear();
  impl->tree.setResolution(header.resolution_m);
  std::istringstream data(bt.substr(header.data_offset));
  impl->tree.readBinaryData(data);
  if (!data || impl->tree.size() != header.nodes) {
    return DataLossError(bt_path + ": octomap could not read the tree (" +
                         std::to_string(impl->tree.size()) + " of " +
                         std::to_string(header.nodes) + " nodes)");
  }
  impl->BuildIndex();
  return BackgroundModel(std::move(impl));
}

}  // namespace rir
