// core/WriteText — writes values as lines of a text file.
//
// Inputs:  VALUES (stream, collected, optional): std.string, std.int64,
//                 std.double or std.bool; one line per packet, in tick order.
//          VALUE  (side, optional): one value of the same types; written as
//                 the first line. May come from a collector (e.g. a count).
//          At least one of them must be connected.
// Outputs: none. The node is a collector: it runs once, after the stream
//          ended, so its side input may be another collector's result. The
//          file is written once, atomically, at Close, and only when every
//          value was formatted: a reader never sees half a file, and a
//          failed run leaves an existing file untouched.
// Params: the binding below (`rir describe core/WriteText` prints them).
// Counters: "lines" written.
// Newlines inside strings are written as "\n" so one value stays one line.
//
// Example:
//   - name: write_count
//     type: core/WriteText
//     inputs: {VALUE: key_frame_count}
//     params: {path: "${output}/count.txt"}

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>

#include "engine/runtime/node.h"
#include "engine/runtime/report.h"
#include "plugins/core/core_nodes.h"

namespace rir::core {
namespace {

std::string EscapeNewlines(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += c;
    }
  }
  return out;
}

StatusOr<std::string> FormatValue(const Packet& packet, int precision) {
  const std::string& key = packet.type_key();
  if (key == TypeKey<std::string>()) {
    return EscapeNewlines(*packet.Get<std::string>().value());
  }
  if (key == TypeKey<int64_t>()) {
    return std::to_string(*packet.Get<int64_t>().value());
  }
  if (key == TypeKey<double>()) {
    std::ostringstream out;
    out << std::setprecision(precision) << *packet.Get<double>().value();
    return out.str();
  }
  if (key == TypeKey<bool>()) {
    return std::string(*packet.Get<bool>().value() ? "true" : "false");
  }
  return InvalidArgumentError(
      "core/WriteText writes std.string, std.int64, std.double or std.bool "
      "values, got " +
      key);
}

struct WriteTextOptions {
  std::string path;
  bool append = false;
  bool with_tick = false;
  int precision = 10;
};

const ParamBinding<WriteTextOptions>& WriteTextParams() {
  static const ParamBinding<WriteTextOptions> b = [] {
    using O = WriteTextOptions;
    ParamBinding<O> p;
    p.Bind("path", &O::path, "text file to write").Required().OutputFile();
    p.Bind("append", &O::append,
           "keep the file's current content and add the lines");
    p.Bind("with_tick", &O::with_tick, "prefix stream lines with the tick");
    p.Bind("precision", &O::precision, "significant digits of doubles")
        .Range(1, 17)
        .Units("digits");
    return p;
  }();
  return b;
}

class WriteText : public Node {
 public:
  static constexpr CollectIn<AnyPayload> kValues{
      "VALUES", "one line per packet", kOptionalPort};
  static constexpr SideIn<AnyPayload> kValue{
      "VALUE", "one value, the first line", kOptionalPort};

  static NodeContract Contract() {
    NodeContract c("core/WriteText",
                   "Writes string/int64/double/bool values as text lines.");
    c.Input(kValues).Input(kValue);
    WriteTextParams().AddTo(&c.params);
    return c;
  }

  Status Open(NodeContext& ctx) override {
    const WriteTextOptions o = WriteTextParams().Apply(ctx.params());
    path_ = o.path;
    precision_ = o.precision;
    with_tick_ = o.with_tick;
    text_.clear();
    lines_ = 0;
    complete_ = false;
    if (path_.empty()) return InvalidArgumentError("path must not be empty");
    if (!ctx.IsConnected(kValues) && !ctx.IsConnected(kValue)) {
      return FailedPreconditionError(
          "nothing to write: connect VALUES (stream) or VALUE (side)");
    }
    if (o.append) {
      // Read at Open so an unreadable file fails before the run, instead
      // of being silently replaced at Close.
      std::error_code ec;
      if (std::filesystem::exists(path_, ec)) {
        std::ifstream in(path_, std::ios::binary);
        if (!in) {
          return FailedPreconditionError("append = true but cannot read " +
                                         path_);
        }
        std::ostringstream existing;
        existing << in.rdbuf();
        text_ = existing.str();
        if (!text_.empty() && text_.back() != '\n') text_ += '\n';
      }
    }
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    if (ctx.IsConnected(kValue)) {
      Packet side = ctx.InputPacket(kValue);
      if (side.IsEmpty()) {
        return FailedPreconditionError("side input VALUE has no value");
      }
      StatusOr<std::string> line = FormatValue(side, precision_);
      if (!line.ok()) return line.status().WithContext("side input VALUE");
      AddLine(*line);
    }
    if (ctx.IsConnected(kValues)) {
      for (const Packet& packet : ctx.Collected(kValues)) {
        StatusOr<std::string> line = FormatValue(packet, precision_);
        if (!line.ok()) {
          return line.status().WithContext("input VALUES: tick " +
                                           std::to_string(packet.tick()));
        }
        AddLine(with_tick_ ? std::to_string(packet.tick()) + " " + *line
                           : *line);
      }
    }
    ctx.AddCounter("lines", static_cast<double>(lines_));
    complete_ = true;
    return Status::Ok();
  }

  Status Close(NodeContext&) override {
    if (!complete_) return Status::Ok();  // keep any earlier file intact
    Status status = WriteFileAtomically(path_, text_);
    if (!status.ok()) return status.WithContext("writing " + path_);
    return Status::Ok();
  }

 private:
  void AddLine(const std::string& line) {
    text_ += line;
    text_ += '\n';
    ++lines_;
  }

  std::string path_;
  int precision_ = 10;
  bool with_tick_ = false;
  std::string text_;  // whole file content, written at Close
  int64_t lines_ = 0;
  bool complete_ = false;  // Process formatted every value
};

}  // namespace

Status RegisterWriteText(NodeRegistry& registry) {
  return registry.Register<WriteText>();
}

}  // namespace rir::core
