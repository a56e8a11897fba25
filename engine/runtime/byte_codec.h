#pragma once
// ByteWriter / ByteReader: the binary form of cached side values (run
// cache, run_cache.h). Fixed-width little-endian integers, doubles as their
// IEEE-754 bits (so a value read back is bit-identical to the one written),
// strings and blobs with a 64-bit length. The reader never reads past the
// end: a short or garbled buffer makes ok() false and every later read
// return zero/empty, so a decoder checks ok() once at the end.
//
//   ByteWriter w;
//   w.U32(3); w.F64(0.1); w.Str("cam0");
//   ByteReader r(w.bytes());
//   uint32_t n = r.U32(); double x = r.F64(); std::string s = r.Str();
//   if (!r.AtEnd()) ... // garbled

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace rir {

class ByteWriter {
 public:
  void U8(uint8_t v) { bytes_.push_back(static_cast<char>(v)); }
  void U32(uint32_t v) { Fixed(v); }
  void U64(uint64_t v) { Fixed(v); }
  void I32(int32_t v) { Fixed(static_cast<uint32_t>(v)); }
  void I64(int64_t v) { Fixed(static_cast<uint64_t>(v)); }
  void F64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    Fixed(bits);
  }
  void Bool(bool v) { U8(v ? 1 : 0); }
  void Str(std::string_view s) {
    U64(s.size());
    bytes_.append(s.data(), s.size());
  }
  // Raw bytes without a length (the caller wrote one).
  void Raw(const void* data, size_t size) {
    bytes_.append(static_cast<const char*>(data), size);
  }

  const std::string& bytes() const { return bytes_; }
  std::string Take() { return std::move(bytes_); }

 private:
  template <typename T>
  void Fixed(T v) {
    char b[sizeof(T)];
    for (size_t i = 0; i < sizeof(T); ++i) {
      b[i] = static_cast<char>((v >> (8 * i)) & 0xff);
    }
    bytes_.append(b, sizeof(T));
  }
  std::string bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}

  uint8_t U8() {
    if (!Need(1)) return 0;
    return static_cast<uint8_t>(bytes_[pos_++]);
  }
  uint32_t U32() { return Fixed<uint32_t>(); }
  uint64_t U64() { return Fixed<uint64_t>(); }
  int32_t I32() { return static_cast<int32_t>(Fixed<uint32_t>()); }
  int64_t I64() { return static_cast<int64_t>(Fixed<uint64_t>()); }
  double F64() {
    const uint64_t bits = Fixed<uint64_t>();
    double v;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  bool Bool() { return U8() != 0; }
  std::string Str() {
    const uint64_t size = U64();
    if (!Need(size)) return std::string();
    std::string s(bytes_.substr(pos_, size));
    pos_ += size;
    return s;
  }
  // Copies `size` raw bytes to `out`; false (and nothing copied) when short.
  bool Raw(void* out, size_t size) {
    if (!Need(size)) return false;
    std::memcpy(out, bytes_.data() + pos_, size);
    pos_ += size;
    return true;
  }
  // A count of items that take at least `min_item_bytes` each: a count that
  // cannot fit in what is left fails the reader (a garbled length must not
  // allocate gigabytes).
  uint64_t Count(size_t min_item_bytes = 1) {
    const uint64_t n = U64();
    if (ok_ && min_item_bytes > 0 && n > Remaining() / min_item_bytes) {
      ok_ = false;
    }
    return ok_ ? n : 0;
  }

  bool ok() const { return ok_; }
  // True when every byte was read and no read failed.
  bool AtEnd() const { return ok_ && pos_ == bytes_.size(); }
  size_t Remaining() const { return bytes_.size() - pos_; }
  void Fail() { ok_ = false; }

 private:
  bool Need(uint64_t n) {
    if (!ok_ || n > bytes_.size() - pos_) {
      ok_ = false;
      return false;
    }
    return true;
  }
  template <typename T>
  T Fixed() {
    if (!Need(sizeof(T))) return 0;
    T v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) {
      v |= static_cast<T>(static_cast<uint8_t>(bytes_[pos_ + i])) << (8 * i);
    }
    pos_ += sizeof(T);
    return v;
  }
  std::string_view bytes_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace rir
