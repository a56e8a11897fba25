#include "engine/runtime/param_text.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "engine/runtime/params.h"
#include "engine/runtime/yaml_error.h"

namespace rir {

std::string FormatNumber(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char buf[64];
  // Whole numbers read best without an exponent ("1000000", not "1e+06").
  if (x == std::floor(x) && std::fabs(x) < 1e15) {
    std::snprintf(buf, sizeof(buf), "%.0f", x);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

namespace {

std::string Trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

// A value that failed to parse, for messages: as written, or '' when empty.
std::string Shown(const std::string& t) { return t.empty() ? "''" : t; }

bool IsPlainSafe(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' ||
                    c == '.' || c == '/' || c == '-' || c == '+' || c == '~';
    if (!ok) return false;
  }
  if (s[0] == '-' || s[0] == '~') return false;
  // Words YAML would read as another type must stay strings.
  static const char* const kReserved[] = {
      "true", "false", "True", "False", "TRUE", "FALSE", "null", "Null",
      "NULL", "yes",   "no",   "on",    "off",  "y",     "n"};
  for (const char* r : kReserved) {
    if (s == r) return false;
  }
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return *end != '\0';  // a number-looking string needs quotes
}

// Strips YAML quotes when `text` is one quoted scalar; otherwise as is.
std::string Unquote(const std::string& text) {
  const std::string t = Trim(text);
  if (t.size() < 2 || (t[0] != '"' && t[0] != '\'') || t.back() != t[0]) {
    return text;
  }
  try {
    YAML::Node n = YAML::Load(t);
    if (n.IsScalar()) return n.Scalar();
  } catch (const YAML::Exception&) {
  }
  return text;
}

Status ParseBool(const ParamDef& def, const std::string& text, bool* out) {
  const std::string t = Trim(text);
  if (t == "true" || t == "True" || t == "TRUE") {
    *out = true;
  } else if (t == "false" || t == "False" || t == "FALSE") {
    *out = false;
  } else {
    return InvalidArgumentError(def.name + " = " + Shown(t) +
                                " is not a bool (write true or false)");
  }
  return Status::Ok();
}

Status ParseInt(const ParamDef& def, const std::string& text, int64_t* out) {
  const std::string t = Trim(text);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0') {
    return InvalidArgumentError(def.name + " = " + Shown(t) +
                                " is not an integer");
  }
  if (errno == ERANGE) {
    return OutOfRangeError(def.name + " = " + t +
                           " does not fit in a 64-bit integer");
  }
  *out = v;
  return Status::Ok();
}

Status ParseDouble(const std::string& name, const std::string& text,
                   double* out) {
  const std::string t = Trim(text);
  char* end = nullptr;
  double v = 0.0;
  if (t == ".inf" || t == "+.inf") {
    v = HUGE_VAL;
  } else if (t == "-.inf") {
    v = -HUGE_VAL;
  } else {
    v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || std::isnan(v)) {
      return InvalidArgumentError(name + " = " + Shown(t) + " is not a number");
    }
  }
  *out = v;
  return Status::Ok();
}

// Elements of a list value: a flow sequence "[a, b]", a single scalar, or
// nothing (empty text or null) for an empty list.
Status ListItems(const ParamDef& def, const std::string& text,
                 std::vector<std::string>* items) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(def.name + " = " + text +
                                " is not a list: " + YamlErrorText(e));
  }
  if (n.IsNull()) return Status::Ok();
  if (n.IsScalar()) {
    items->push_back(n.Scalar());
    return Status::Ok();
  }
  if (!n.IsSequence()) {
    return InvalidArgumentError(def.name + " = " + text +
                                " is not a list (write [a, b, ...])");
  }
  for (size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) {
      return InvalidArgumentError(def.name + "[" + std::to_string(i) + "] in " +
                                  text + " is not a scalar");
    }
    items->push_back(n[i].Scalar());
  }
  return Status::Ok();
}

}  // namespace

std::string QuoteIfNeeded(const std::string& s) {
  if (IsPlainSafe(s)) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

StatusOr<ParamValue> ParseParamValue(const ParamDef& def,
                                     const std::string& text) {
  ParamValue value;
  switch (def.type) {
    case ParamType::kBool: {
      bool b = false;
      RIR_RETURN_IF_ERROR(ParseBool(def, text, &b));
      value = b;
      break;
    }
    case ParamType::kInt: {
      int64_t i = 0;
      RIR_RETURN_IF_ERROR(ParseInt(def, text, &i));
      value = i;
      break;
    }
    case ParamType::kDouble: {
      double d = 0.0;
      RIR_RETURN_IF_ERROR(ParseDouble(def.name, text, &d));
      value = d;
      break;
    }
    case ParamType::kString:
    case ParamType::kPath:
    case ParamType::kEnum:
      value = Unquote(text);
      break;
    case ParamType::kNumberList: {
      std::vector<std::string> items;
      RIR_RETURN_IF_ERROR(ListItems(def, text, &items));
      std::vector<double> xs(items.size());
      for (size_t i = 0; i < items.size(); ++i) {
        RIR_RETURN_IF_ERROR(ParseDouble(
            def.name + "[" + std::to_string(i) + "]", items[i], &xs[i]));
      }
      value = std::move(xs);
      break;
    }
    case ParamType::kStringList: {
      std::vector<std::string> items;
      RIR_RETURN_IF_ERROR(ListItems(def, text, &items));
      value = std::move(items);
      break;
    }
  }
  RIR_RETURN_IF_ERROR(def.Check(value));
  return value;
}

}  // namespace rir
