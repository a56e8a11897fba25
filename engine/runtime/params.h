#pragma once
// Parameter specs and values of a node.
//
// A node declares each parameter once (name, type, default, range or
// choices, units, one line of doc). That declaration drives YAML validation,
// the generated JSON Schema, `rir describe` (and the README tables made from
// it), and the defaults-are-valid check of NodeContract::Check.
//
// Two ways to declare:
//  - a node whose algorithm takes an options struct binds each parameter to
//    a field of it (param_binding.h): the default is the field's initial
//    value and the node gets the filled struct back,
//      SfmOptions o = SfmParams().Apply(ctx.params());
//  - a node without such a struct (a writer's output path, a core node's
//    two numbers) declares with ParamSpec's builders and reads with the
//    getters of Params:
//
//   ParamSpec spec;
//   spec.Int("segment_frames", 1000, "frames per SfM segment")
//       .Range(1, 1000000).Units("frames");
//   spec.Enum("mode", "planar", {"planar", "free"}, "pose model");

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

enum class ParamType {
  kBool,
  kInt,
  kDouble,
  kString,
  kPath,  // a string naming a file or folder; relative paths resolve
          // against the graph file's folder unless they exist from the cwd
  kEnum,  // a string out of `choices`
  kNumberList,
  kStringList,
};
const char* ParamTypeName(ParamType type);
// True for kNumberList and kStringList, the types that take a YAML list.
bool IsListType(ParamType type);

using ParamValue = std::variant<bool, int64_t, double, std::string,
                                std::vector<double>, std::vector<std::string>>;

// Renders a value the way it would be written in YAML ("0.3", "[1, 2]").
std::string ParamValueToString(const ParamValue& value);

// What a kPath parameter names: something the node reads, or an output it
// writes. `rir run` checks every output before the graph runs
// (output_check.h), so an unwritable folder is found in a second, not
// after hours of computing.
enum class PathRole { kInput, kOutputFile, kOutputFolder };

struct ParamDef {
  std::string name;
  ParamType type = ParamType::kString;
  ParamValue default_value;
  std::string doc;
  std::string units;                 // "m", "px", "deg", "frames", ...
  std::optional<double> min, max;    // inclusive; numbers and list elements
  std::vector<std::string> choices;  // kEnum only
  bool required = false;             // no usable default: must be set
  PathRole path_role = PathRole::kInput;  // kPath only

  // Checks `value` against type, range and choices. The message reads like
  // Ceres' option checks: "segment_frames = -3 violates segment_frames >= 1".
  Status Check(const ParamValue& value) const;
};

class ParamSpec {
 public:
  // Builders return the new definition so that Range/Units/Required chain.
  class Builder {
   public:
    explicit Builder(ParamDef* def) : def_(def) {}
    Builder& Range(double min, double max);
    Builder& Min(double min);
    Builder& Max(double max);
    Builder& Units(std::string units);
    Builder& Required();
    // kPath: the node writes this file (atomically, so its folder must take
    // new files) / creates this folder and writes into it.
    Builder& OutputFile();
    Builder& OutputFolder();

   private:
    ParamDef* def_;
  };

  Builder Bool(std::string name, bool def, std::string doc);
  Builder Int(std::string name, int64_t def, std::string doc);
  Builder Double(std::string name, double def, std::string doc);
  Builder String(std::string name, std::string def, std::string doc);
  Builder Path(std::string name, std::string def, std::string doc);
  Builder Enum(std::string name, std::string def,
               std::vector<std::string> choices, std::string doc);
  Builder NumberList(std::string name, std::vector<double> def,
                     std::string doc);
  Builder StringList(std::string name, std::vector<std::string> def,
                     std::string doc);

  // Appends a whole definition (ParamBinding's way in); the reference is
  // valid until the next addition.
  ParamDef& AddDef(ParamDef def);

  const std::vector<ParamDef>& defs() const { return defs_; }
  const ParamDef* Find(const std::string& name) const;

 private:
  Builder Add(ParamDef def);
  std::vector<ParamDef> defs_;
};

// Resolved parameter values of one node instance: every declared parameter
// has a value (the default unless set). Getters on an undeclared name or of
// the wrong type abort: that is a bug in the node, not in the user's graph,
// and the defaults-are-valid test catches it.
class Params {
 public:
  Params() = default;
  // Values of all defaults of `spec`.
  static Params Defaults(const ParamSpec& spec);

  void Set(const std::string& name, ParamValue value);
  bool Has(const std::string& name) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }

  bool GetBool(const std::string& name) const;
  int64_t GetInt(const std::string& name) const;
  double GetDouble(const std::string& name) const;  // also accepts an int
  const std::string& GetString(const std::string& name) const;  // str/path/enum
  const std::vector<double>& GetNumbers(const std::string& name) const;
  const std::vector<std::string>& GetStrings(const std::string& name) const;

 private:
  const ParamValue& GetValue(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

// Parses `text` (a YAML scalar or flow sequence as written in a graph file or
// after --set) into a value of `def`'s type, then checks it. Errors do not
// name a file: the caller adds file:line and node context.
StatusOr<ParamValue> ParseParamValue(const ParamDef& def,
                                     const std::string& text);

}  // namespace rir
