#include "engine/runtime/params.h"

#include <cstdio>
#include <cstdlib>
#include <utility>

#include "engine/runtime/param_binding.h"
#include "engine/runtime/param_text.h"

namespace rir {

bool IsListType(ParamType type) {
  return type == ParamType::kNumberList || type == ParamType::kStringList;
}

const char* ParamTypeName(ParamType type) {
  switch (type) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
    case ParamType::kPath:
      return "path";
    case ParamType::kEnum:
      return "enum";
    case ParamType::kNumberList:
      return "number list";
    case ParamType::kStringList:
      return "string list";
  }
  return "unknown";
}

namespace {

// The variant alternative a parameter type stores its value in.
size_t StorageIndex(ParamType type) {
  switch (type) {
    case ParamType::kBool:
      return 0;
    case ParamType::kInt:
      return 1;
    case ParamType::kDouble:
      return 2;
    case ParamType::kString:
    case ParamType::kPath:
    case ParamType::kEnum:
      return 3;
    case ParamType::kNumberList:
      return 4;
    case ParamType::kStringList:
      return 5;
  }
  return 3;
}

const char* StorageName(size_t index) {
  static const char* const kNames[] = {"bool",   "int",         "double",
                                       "string", "number list", "string list"};
  return index < 6 ? kNames[index] : "unknown";
}

// Checks one number against the inclusive range of `def`; `what` is the
// left-hand side of the message ("factor" or "sizes[2]").
Status CheckRange(const ParamDef& def, const std::string& what,
                  const std::string& rule_lhs, double x,
                  const std::string& shown) {
  if (def.min && x < *def.min) {
    return OutOfRangeError(what + " = " + shown + " violates " + rule_lhs +
                           " >= " + FormatNumber(*def.min));
  }
  if (def.max && x > *def.max) {
    return OutOfRangeError(what + " = " + shown + " violates " + rule_lhs +
                           " <= " + FormatNumber(*def.max));
  }
  return Status::Ok();
}

}  // namespace

std::string ParamValueToString(const ParamValue& value) {
  switch (value.index()) {
    case 0:
      return std::get<bool>(value) ? "true" : "false";
    case 1:
      return std::to_string(std::get<int64_t>(value));
    case 2:
      return FormatNumber(std::get<double>(value));
    case 3:
      return QuoteIfNeeded(std::get<std::string>(value));
    case 4: {
      std::string out = "[";
      for (double x : std::get<std::vector<double>>(value)) {
        if (out.size() > 1) out += ", ";
        out += FormatNumber(x);
      }
      return out + "]";
    }
    case 5: {
      std::string out = "[";
      for (const std::string& s : std::get<std::vector<std::string>>(value)) {
        if (out.size() > 1) out += ", ";
        out += QuoteIfNeeded(s);
      }
      return out + "]";
    }
  }
  return "";
}

Status ParamDef::Check(const ParamValue& value) const {
  const size_t want = StorageIndex(type);
  // Ints are valid doubles: YAML writes 2 for 2.0.
  const bool int_as_double = type == ParamType::kDouble && value.index() == 1;
  if (value.index() != want && !int_as_double) {
    return InvalidArgumentError(name + " = " + ParamValueToString(value) +
                                " is a " + StorageName(value.index()) +
                                ", but " + name + " is a " +
                                ParamTypeName(type));
  }
  const std::string shown = ParamValueToString(value);
  switch (type) {
    case ParamType::kInt:
      return CheckRange(*this, name, name,
                        static_cast<double>(std::get<int64_t>(value)), shown);
    case ParamType::kDouble: {
      const double x = int_as_double
                           ? static_cast<double>(std::get<int64_t>(value))
                           : std::get<double>(value);
      return CheckRange(*this, name, name, x, shown);
    }
    case ParamType::kEnum: {
      const std::string& s = std::get<std::string>(value);
      for (const std::string& c : choices) {
        if (c == s) return Status::Ok();
      }
      std::string set;
      for (const std::string& c : choices) {
        set += set.empty() ? "" : ", ";
        set += c;
      }
      return InvalidArgumentError(name + " = " + shown + " violates " + name +
                                  " in {" + set + "}");
    }
    case ParamType::kNumberList: {
      const auto& xs = std::get<std::vector<double>>(value);
      for (size_t i = 0; i < xs.size(); ++i) {
        RIR_RETURN_IF_ERROR(
            CheckRange(*this, name + "[" + std::to_string(i) + "]",
                       name + "[i]", xs[i], FormatNumber(xs[i])));
      }
      return Status::Ok();
    }
    default:
      return Status::Ok();
  }
}

ParamSpec::Builder& ParamSpec::Builder::Range(double min, double max) {
  def_->min = min;
  def_->max = max;
  return *this;
}
ParamSpec::Builder& ParamSpec::Builder::Min(double min) {
  def_->min = min;
  return *this;
}
ParamSpec::Builder& ParamSpec::Builder::Max(double max) {
  def_->max = max;
  return *this;
}
ParamSpec::Builder& ParamSpec::Builder::Units(std::string units) {
  def_->units = std::move(units);
  return *this;
}
ParamSpec::Builder& ParamSpec::Builder::Required() {
  def_->required = true;
  return *this;
}

ParamSpec::Builder& ParamSpec::Builder::OutputFile() {
  def_->path_role = PathRole::kOutputFile;
  return *this;
}
ParamSpec::Builder& ParamSpec::Builder::OutputFolder() {
  def_->path_role = PathRole::kOutputFolder;
  return *this;
}

ParamDef& ParamSpec::AddDef(ParamDef def) {
  defs_.push_back(std::move(def));
  return defs_.back();
}

ParamSpec::Builder ParamSpec::Add(ParamDef def) {
  defs_.push_back(std::move(def));
  // A Builder is used right away in the chained declaration, before the next
  // Add could reallocate defs_.
  return Builder(&defs_.back());
}

namespace {
ParamDef MakeDef(std::string name, ParamType type, ParamValue def,
                 std::string doc) {
  ParamDef d;
  d.name = std::move(name);
  d.type = type;
  d.default_value = std::move(def);
  d.doc = std::move(doc);
  return d;
}
}  // namespace

ParamSpec::Builder ParamSpec::Bool(std::string name, bool def,
                                   std::string doc) {
  return Add(MakeDef(std::move(name), ParamType::kBool, def, std::move(doc)));
}
ParamSpec::Builder ParamSpec::Int(std::string name, int64_t def,
                                  std::string doc) {
  return Add(MakeDef(std::move(name), ParamType::kInt, def, std::move(doc)));
}
ParamSpec::Builder ParamSpec::Double(std::string name, double def,
                                     std::string doc) {
  return Add(MakeDef(std::move(name), ParamType::kDouble, def, std::move(doc)));
}
ParamSpec::Builder ParamSpec::String(std::string name, std::string def,
                                     std::string doc) {
  return Add(MakeDef(std::move(name), ParamType::kString, std::move(def),
                     std::move(doc)));
}
ParamSpec::Builder ParamSpec::Path(std::string name, std::string def,
                                   std::string doc) {
  return Add(MakeDef(std::move(name), ParamType::kPath, std::move(def),
                     std::move(doc)));
}
ParamSpec::Builder ParamSpec::Enum(std::string name, std::string def,
                                   std::vector<std::string> choices,
                                   std::string doc) {
  ParamDef d = MakeDef(std::move(name), ParamType::kEnum, std::move(def),
                       std::move(doc));
  d.choices = std::move(choices);
  return Add(std::move(d));
}
ParamSpec::Builder ParamSpec::NumberList(std::string name,
                                         std::vector<double> def,
                                         std::string doc) {
  return Add(MakeDef(std::move(name), ParamType::kNumberList, std::move(def),
                     std::move(doc)));
}
ParamSpec::Builder ParamSpec::StringList(std::string name,
                                         std::vector<std::string> def,
                                         std::string doc) {
  return Add(MakeDef(std::move(name), ParamType::kStringList, std::move(def),
                     std::move(doc)));
}

const ParamDef* ParamSpec::Find(const std::string& name) const {
  for (const ParamDef& d : defs_) {
    if (d.name == name) return &d;
  }
  return nullptr;
}

Params Params::Defaults(const ParamSpec& spec) {
  Params p;
  for (const ParamDef& d : spec.defs()) p.Set(d.name, d.default_value);
  return p;
}

void Params::Set(const std::string& name, ParamValue value) {
  values_[name] = std::move(value);
}

bool Params::Has(const std::string& name) const {
  return values_.count(name) > 0;
}

namespace {
[[noreturn]] void AbortParamBug(const std::string& name, const char* want,
                                const std::string& why) {
  std::fprintf(stderr,
               "rir: bug in a node: Params::Get%s(\"%s\"): %s (declare the "
               "parameter in the node's contract with the matching type)\n",
               want, name.c_str(), why.c_str());
  std::abort();
}

template <typename T>
const T& GetAs(const std::map<std::string, ParamValue>& values,
               const std::string& name, const char* getter) {
  auto it = values.find(name);
  if (it == values.end()) AbortParamBug(name, getter, "no such parameter");
  const T* v = std::get_if<T>(&it->second);
  if (v == nullptr) {
    AbortParamBug(name, getter,
                  std::string("the parameter holds a ") +
                      StorageName(it->second.index()));
  }
  return *v;
}
}  // namespace

namespace param_binding_internal {
void AbortBindingBug(const std::string& name, const std::string& why) {
  std::fprintf(stderr, "rir: bug in a node: the binding of param %s: %s\n",
               name.c_str(), why.c_str());
  std::abort();
}
}  // namespace param_binding_internal

const ParamValue& Params::GetValue(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) AbortParamBug(name, "Value", "no such parameter");
  return it->second;
}

bool Params::GetBool(const std::string& name) const {
  return GetAs<bool>(values_, name, "Bool");
}
int64_t Params::GetInt(const std::string& name) const {
  return GetAs<int64_t>(values_, name, "Int");
}
double Params::GetDouble(const std::string& name) const {
  const ParamValue& v = GetValue(name);
  if (const int64_t* i = std::get_if<int64_t>(&v)) {
    return static_cast<double>(*i);
  }
  return GetAs<double>(values_, name, "Double");
}
const std::string& Params::GetString(const std::string& name) const {
  return GetAs<std::string>(values_, name, "String");
}
const std::vector<double>& Params::GetNumbers(const std::string& name) const {
  return GetAs<std::vector<double>>(values_, name, "Numbers");
}
const std::vector<std::string>& Params::GetStrings(
    const std::string& name) const {
  return GetAs<std::vector<std::string>>(values_, name, "Strings");
}

}  // namespace rir
