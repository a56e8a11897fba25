#pragma once
// Parameters bound to the fields of a node's options struct.
//
// A node whose algorithm takes an options struct declares each parameter
// once, as a binding of a name to a field: the type comes from the field,
// the default is the field's initial value in a default-constructed struct,
// and the node gets the filled struct back from the resolved params.
// Nothing is copied by string and no default is written twice.
//
//   struct Kernel { double sigma = 1.5; };
//   struct BlurOptions {
//     int radius_px = 3;
//     Kernel kernel;
//     std::string border = "reflect";
//   };
//
//   // One binding per node type, built once (a function-local static).
//   const ParamBinding<BlurOptions>& BlurParams() {
//     static const ParamBinding<BlurOptions> b = [] {
//       ParamBinding<BlurOptions> b;
//       b.Bind("radius_px", &BlurOptions::radius_px, "blur radius")
//           .Range(0, 100)
//           .Units("px");
//       // A field of a nested struct: a chain of member pointers.
//       b.Bind("sigma", Field(&BlurOptions::kernel, &Kernel::sigma),
//              "kernel width");
//       // A string field out of a fixed set is an enum parameter.
//       b.Bind("border", &BlurOptions::border, "border handling")
//           .Choices({"reflect", "zero"});
//       return b;
//     }();
//     return b;
//   }
//
//   // In Contract():   BlurParams().AddTo(&c.params);
//   // In Open/Process: BlurOptions o = BlurParams().Apply(ctx.params());
//
// The param name is the field's name unless the field sits in a nested
// struct (then prefix_field, e.g. depth_check_min_agree_fraction for
// depth_check.min_agree_fraction), so a reader finds one from the other.
//
// Field types: bool; int, int64_t, size_t and other integers (an int param;
// the declared range must fit the field, and without one the field's own
// limits are the range); double and float (a double param); std::string (a
// string, or an enum with Choices); std::vector<double> and
// std::vector<std::string> (lists); a C++ enum with BindEnum and a name per
// value. Any other field type does not compile.
//
// A string field can also be a path (Path, OutputFile, OutputFolder) and
// any field Required. A node without an options struct (a writer whose one
// param is its output folder) declares with ParamSpec (params.h) instead.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/runtime/params.h"

namespace rir {

// A chain of member pointers to a field of a nested struct:
// Field(&SfmOptions::depth_check, &DepthCheckOptions::min_agree_fraction).
template <typename Options, typename... Members>
struct FieldPath {
  std::tuple<Members...> members;
};

namespace param_binding_internal {

template <typename M>
struct Member;
template <typename C, typename F>
struct Member<F C::*> {
  using Class = C;
  using Type = F;
};

// The type of the field at the end of a member-pointer chain from T.
template <typename T, typename... Ms>
struct ChainType {
  using type = T;
};
template <typename T, typename M, typename... Ms>
struct ChainType<T, M, Ms...> {
  using type = typename ChainType<typename Member<M>::Type, Ms...>::type;
};

template <typename T, typename M>
auto& Deref(T& object, M member) {
  return object.*member;
}
template <typename T, typename M, typename M2, typename... Ms>
auto& Deref(T& object, M member, M2 next, Ms... rest) {
  return Deref(object.*member, next, rest...);
}

// The parameter type a field of type F is declared as.
template <typename F>
constexpr ParamType TypeOfField() {
  if constexpr (std::is_same_v<F, bool>) {
    return ParamType::kBool;
  } else if constexpr (std::is_integral_v<F>) {
    return ParamType::kInt;
  } else if constexpr (std::is_floating_point_v<F>) {
    return ParamType::kDouble;
  } else if constexpr (std::is_same_v<F, std::string>) {
    return ParamType::kString;
  } else if constexpr (std::is_same_v<F, std::vector<double>>) {
    return ParamType::kNumberList;
  } else if constexpr (std::is_same_v<F, std::vector<std::string>>) {
    return ParamType::kStringList;
  } else {
    static_assert(!sizeof(F*),
                  "ParamBinding: a field must be bool, an integer, double, "
                  "float, std::string, std::vector<double> or "
                  "std::vector<std::string> (a C++ enum: BindEnum)");
    return ParamType::kString;
  }
}

template <typename F>
ParamValue ToValue(const F& field) {
  if constexpr (std::is_same_v<F, bool>) {
    return field;
  } else if constexpr (std::is_integral_v<F>) {
    return static_cast<int64_t>(field);
  } else if constexpr (std::is_floating_point_v<F>) {
    return static_cast<double>(field);
  } else {
    return field;
  }
}

// The smallest and largest int param value an integer field F holds (the
// int params are 64-bit).
template <typename F>
constexpr double FieldMin() {
  return std::is_signed_v<F>
             ? static_cast<double>(std::numeric_limits<F>::lowest())
             : 0.0;
}
template <typename F>
constexpr double FieldMax() {
  return sizeof(F) < sizeof(int64_t) ||
                 (sizeof(F) == sizeof(int64_t) && std::is_signed_v<F>)
             ? static_cast<double>(std::numeric_limits<F>::max())
             : static_cast<double>(std::numeric_limits<int64_t>::max());
}

// Stores `value` in *field; false when the value is not of the field's
// parameter type.
template <typename F>
bool FromValue(const ParamValue& value, F* field) {
  if constexpr (std::is_same_v<F, bool>) {
    const bool* b = std::get_if<bool>(&value);
    if (b != nullptr) *field = *b;
    return b != nullptr;
  } else if constexpr (std::is_integral_v<F>) {
    const int64_t* i = std::get_if<int64_t>(&value);
    // In range by the declared range (Builder: it fits F) and the check of
    // every value against it.
    if (i == nullptr || static_cast<double>(*i) < FieldMin<F>() ||
        static_cast<double>(*i) > FieldMax<F>()) {
      return false;
    }
    *field = static_cast<F>(*i);
    return true;
  } else if constexpr (std::is_floating_point_v<F>) {
    if (const int64_t* i = std::get_if<int64_t>(&value)) {
      *field = static_cast<F>(*i);
      return true;
    }
    const double* d = std::get_if<double>(&value);
    if (d != nullptr) *field = static_cast<F>(*d);
    return d != nullptr;
  } else {
    const F* v = std::get_if<F>(&value);
    if (v != nullptr) *field = *v;
    return v != nullptr;
  }
}

// Prints what is wrong with the binding of `name` and aborts: a bug in the
// node, not in the user's graph (as Params' getters).
[[noreturn]] void AbortBindingBug(const std::string& name,
                                  const std::string& why);

}  // namespace param_binding_internal

// Field(&Outer::inner, &Inner::value, ...): the field `value` of the struct
// `inner` of Outer, for ParamBinding<Outer>::Bind.
template <typename First, typename... Rest>
auto Field(First first, Rest... rest) {
  using Options = typename param_binding_internal::Member<First>::Class;
  return FieldPath<Options, First, Rest...>{
      std::tuple<First, Rest...>(first, rest...)};
}

template <typename Options>
class ParamBinding {
 public:
  // Returned by Bind: the ParamSpec builder's Range/Min/Max/Units, checked
  // against the field (a range an integer field cannot hold aborts when the
  // contract is built, i.e. when the plugin registers), plus Choices.
  class Builder {
   public:
    Builder(ParamDef* def, double field_min, double field_max)
        : def_(def), field_min_(field_min), field_max_(field_max) {}
    Builder& Range(double min, double max) { return Min(min).Max(max); }
    Builder& Min(double min) {
      Fits(min);
      def_->min = min;
      return *this;
    }
    Builder& Max(double max) {
      Fits(max);
      def_->max = max;
      return *this;
    }
    Builder& Units(std::string units) {
      def_->units = std::move(units);
      return *this;
    }
    // A std::string field that takes one of `choices` (an enum parameter).
    Builder& Choices(std::vector<std::string> choices) {
      if (def_->type != ParamType::kString) {
        param_binding_internal::AbortBindingBug(
            def_->name, "Choices on a field that is not a std::string");
      }
      def_->type = ParamType::kEnum;
      def_->choices = std::move(choices);
      return *this;
    }

    // A std::string field naming a file or folder (a kPath parameter, see
    // ParamType), optionally one the node writes.
    Builder& Path() {
      if (def_->type != ParamType::kString) {
        param_binding_internal::AbortBindingBug(
            def_->name, "Path on a field that is not a std::string");
      }
      def_->type = ParamType::kPath;
      return *this;
    }
    Builder& OutputFile() {
      Path();
      def_->path_role = PathRole::kOutputFile;
      return *this;
    }
    Builder& OutputFolder() {
      Path();
      def_->path_role = PathRole::kOutputFolder;
      return *this;
    }
    // No usable default: the graph must set it.
    Builder& Required() {
      def_->required = true;
      return *this;
    }

   private:
    void Fits(double bound) const {
      if (bound < field_min_ || bound > field_max_) {
        param_binding_internal::AbortBindingBug(
            def_->name, "the range bound " + ParamValueToString(bound) +
                            " does not fit the field's type [" +
                            ParamValueToString(field_min_) + ", " +
                            ParamValueToString(field_max_) + "]");
      }
    }
    ParamDef* def_;
    double field_min_, field_max_;
  };

  // Binds `name` to the field `member` of Options.
  template <typename F>
  Builder Bind(std::string name, F Options::*member, std::string doc) {
    return Bind(std::move(name), Field(member), std::move(doc));
  }

  // Binds `name` to a field of a nested struct (Field(...)).
  template <typename... Members>
  Builder Bind(std::string name, FieldPath<Options, Members...> path,
               std::string doc) {
    using F =
        typename param_binding_internal::ChainType<Options, Members...>::type;
    auto access = Accessor(path);
    Options defaults{};
    ParamDef def;
    def.name = std::move(name);
    def.type = param_binding_internal::TypeOfField<F>();
    def.default_value = param_binding_internal::ToValue(access(defaults));
    def.doc = std::move(doc);
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    if constexpr (std::is_integral_v<F> && !std::is_same_v<F, bool>) {
      lo = param_binding_internal::FieldMin<F>();
      hi = param_binding_internal::FieldMax<F>();
      // The field's own limits until a Range narrows them, so that every
      // value that passes the check fits the field. An int64_t field needs
      // none.
      if (lo > param_binding_internal::FieldMin<int64_t>()) def.min = lo;
      if (hi < param_binding_internal::FieldMax<int64_t>()) def.max = hi;
    }
    const std::string bound = def.name;
    setters_.push_back(
        {bound, [access, bound](const ParamValue& v, Options* o) {
           if (!param_binding_internal::FromValue(v, &access(*o))) {
             param_binding_internal::AbortBindingBug(
                 bound, "the value " + ParamValueToString(v) +
                            " does not fit the bound field");
           }
         }});
    return Builder(&spec_.AddDef(std::move(def)), lo, hi);
  }

  // Binds `name` to a C++ enum field (a member pointer or a Field(...));
  // `names` gives every value its parameter text (the enum parameter's
  // choices, in this order).
  template <typename E>
  Builder BindEnum(std::string name, E Options::*member,
                   std::vector<std::pair<std::string, E>> names,
                   std::string doc) {
    return BindEnum(std::move(name), Field(member), std::move(names),
                    std::move(doc));
  }
  template <typename... Members>
  Builder BindEnum(
      std::string name, FieldPath<Options, Members...> path,
      std::vector<
          std::pair<std::string, typename param_binding_internal::ChainType<
                                     Options, Members...>::type>>
          names,
      std::string doc) {
    using E =
        typename param_binding_internal::ChainType<Options, Members...>::type;
    static_assert(std::is_enum_v<E>, "BindEnum takes an enum field");
    auto access = Accessor(path);
    Options defaults{};
    ParamDef def;
    def.name = std::move(name);
    def.type = ParamType::kEnum;
    def.doc = std::move(doc);
    bool named = false;
    for (const auto& [text, value] : names) {
      def.choices.push_back(text);
      if (value == access(defaults) && !named) {
        def.default_value = text;
        named = true;
      }
    }
    if (!named) {
      param_binding_internal::AbortBindingBug(
          def.name, "the field's default value has no name");
    }
    const std::string bound = def.name;
    setters_.push_back(
        {bound, [access, names, bound](const ParamValue& v, Options* o) {
           const std::string* text = std::get_if<std::string>(&v);
           for (const auto& [n, value] : names) {
             if (text != nullptr && n == *text) {
               access(*o) = value;
               return;
             }
           }
           param_binding_internal::AbortBindingBug(
               bound, "no enum value is named " + ParamValueToString(v));
         }});
    return Builder(&spec_.AddDef(std::move(def)),
                   -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity());
  }

  // The declarations, in binding order.
  const ParamSpec& spec() const { return spec_; }

  // Appends the declarations to a node's contract params (in Contract()).
  // NodeContract::Check then checks each default against its range and
  // choices: a field initialised outside its declared range fails the
  // contract when the plugin registers.
  void AddTo(ParamSpec* params) const {
    for (const ParamDef& d : spec_.defs()) params->AddDef(d);
  }

  // A default-constructed Options with every bound field set from `params`
  // (the resolved values of a contract that AddTo filled, so every value is
  // of its field's type and within its range). A missing name or a value
  // that does not fit aborts: the node passed params of another contract.
  Options Apply(const Params& params) const {
    Options o{};
    for (const Setter& s : setters_) {
      if (!params.Has(s.name)) {
        param_binding_internal::AbortBindingBug(
            s.name, "not in the params (AddTo the node's contract)");
      }
      s.set(params.values().at(s.name), &o);
    }
    return o;
  }

 private:
  // A function from an Options to the field at the end of `path`.
  template <typename... Members>
  static auto Accessor(FieldPath<Options, Members...> path) {
    using F =
        typename param_binding_internal::ChainType<Options, Members...>::type;
    return [path](Options& o) -> F& {
      return std::apply(
          [&o](auto... m) -> F& {
            return param_binding_internal::Deref(o, m...);
          },
          path.members);
    };
  }

  struct Setter {
    std::string name;
    std::function<void(const ParamValue&, Options*)> set;
  };
  ParamSpec spec_;
  std::vector<Setter> setters_;
};

}  // namespace rir
