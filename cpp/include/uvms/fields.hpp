#pragma once
/// @file
/// One declaration of the fields of each configuration struct. Beside each struct (BodyParameters
/// in model/body.hpp, ControllerConfig in control/adaptive_controller.hpp, ...) a function
///
///     constexpr auto fields(Tag<BodyParameters>) {
///       return std::make_tuple(field("mass", &BodyParameters::mass, "[kg], > 0"), ...);
///     }
///
/// lists its fields once: the key, the member, a one-line description with the unit (the
/// comment in a scenario file and the Python docstring) and how the field is read (required or
/// optional, .inf accepted, a size tied to the n joints, an integer range). The scenario reader
/// and writer (io/), exact equality (same_fields below) and the Python attributes
/// (python/bindings/bind_fields.hpp) walk these tables, so adding a field to a struct is one
/// line here plus its documentation and tests. The checks of a value that need the whole model
/// (positive masses, SPD inertias, gains that fit n) stay in the structs' validate() and in
/// ChainModel, which the reader calls.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace uvms {

/// Names a struct type for fields(): `fields(Tag<T>{})` finds the table by argument lookup.
template <class T>
struct Tag {
  using type = T;
};

/// How a field appears in a scenario file.
enum class Presence : unsigned char {
  Required,   ///< must be given; always written
  Defaulted,  ///< may be left out (then the struct's default); always written
  Optional,   ///< may be left out; written only when it differs from the struct's default
};

/// The length of a dynamic vector or of a list, in terms of the n joints of the chain.
enum class Count : unsigned char {
  Any,        ///< any length (the struct's validate() decides)
  N,          ///< n entries (one per joint)
  N1,         ///< n + 1 entries (one per body)
  NOrAbsent,  ///< n entries when given; empty when left out (Optional)
};

/// How a field is read, written and compared (see Field's modifiers).
struct FieldRule {
  Presence presence = Presence::Required;
  bool allow_inf = false;           ///< ±.inf accepted (limits; "never" times)
  Count count = Count::Any;         ///< dynamic vectors and lists
  long long lo = 0, hi = -1;        ///< integers: accepted range [lo, hi] (hi < lo: any)
  bool hi_is_n = false;             ///< integers: the upper bound is n
  bool flow = false;                ///< a struct written on one line ({a: 1, b: 2})
  bool compared = true;             ///< part of exact equality (false: a label, e.g. a name)
  bool custom = false;              ///< read and written by the owner's reader, not generically
  const char* section = nullptr;    ///< written under this key of the owner (task:, run:)
  const char* in_list = nullptr;    ///< entry k stored in entry k of the owner's list of this name
  const char* attribute = nullptr;  ///< the Python attribute, where it is not the key (the member)
};

/// One field of struct S: its key in a scenario file, the member, a description with the unit.
template <class S, class M>
struct Field {
  using Struct = S;
  using Member = M;
  const char* name;
  M S::*member;
  const char* doc;
  FieldRule rule{};

  // modifiers, for the tables: field("h0_max", &C::h0_max, "...").inf().optional()
  constexpr Field optional() const {
    return with([](FieldRule& r) { r.presence = Presence::Optional; });
  }
  constexpr Field defaulted() const {
    return with([](FieldRule& r) { r.presence = Presence::Defaulted; });
  }
  constexpr Field inf() const {
    return with([](FieldRule& r) { r.allow_inf = true; });
  }
  constexpr Field per_joint() const {
    return with([](FieldRule& r) { r.count = Count::N; });
  }
  constexpr Field per_body() const {
    return with([](FieldRule& r) { r.count = Count::N1; });
  }
  constexpr Field per_joint_or_absent() const {
    return with([](FieldRule& r) {
      r.count = Count::NOrAbsent;
      r.presence = Presence::Optional;
    });
  }
  constexpr Field range(long long lo, long long hi) const {
    return with([lo, hi](FieldRule& r) {
      r.lo = lo;
      r.hi = hi;
    });
  }
  constexpr Field up_to_n(long long lo) const {
    return with([lo](FieldRule& r) {
      r.lo = lo;
      r.hi = lo;
      r.hi_is_n = true;
    });
  }
  constexpr Field flow() const {
    return with([](FieldRule& r) { r.flow = true; });
  }
  constexpr Field label() const {
    return with([](FieldRule& r) { r.compared = false; });
  }
  constexpr Field custom() const {
    return with([](FieldRule& r) { r.custom = true; });
  }
  constexpr Field in_section(const char* s) const {
    return with([s](FieldRule& r) { r.section = s; });
  }
  constexpr Field as_attribute(const char* a) const {
    return with([a](FieldRule& r) { r.attribute = a; });
  }
  constexpr Field in_list(const char* l) const {
    return with([l](FieldRule& r) { r.in_list = l; });
  }

 private:
  template <class F>
  constexpr Field with(F f) const {
    Field g = *this;
    f(g.rule);
    return g;
  }
};

/// A table entry: field("mass", &BodyParameters::mass, "[kg], > 0").
template <class S, class M>
constexpr Field<S, M> field(const char* name, M S::*member, const char* doc) {
  return Field<S, M>{name, member, doc};
}

/// True when T declares a field table.
template <class T, class = void>
struct has_fields : std::false_type {};
template <class T>
struct has_fields<T, std::void_t<decltype(fields(Tag<T>{}))>> : std::true_type {};
template <class T>
inline constexpr bool has_fields_v = has_fields<T>::value;

/// Calls f(field) for every entry of T's table, in order.
template <class T, class F>
void for_each_field(F&& f) {
  std::apply([&](const auto&... fl) { (f(fl), ...); }, fields(Tag<T>{}));
}

/// Names of an enum's values in files and messages: enum_names(Tag<E>) returns an array of
/// (name, value) pairs declared beside the enum.
template <class E, class = void>
struct has_enum_names : std::false_type {};
template <class E>
struct has_enum_names<E, std::void_t<decltype(enum_names(Tag<E>{}))>> : std::true_type {};

template <class E>
const char* enum_name(E e) {
  for (const auto& [name, value] : enum_names(Tag<E>{}))
    if (value == e) return name;
  return "?";
}

template <class M>
struct is_vector_of : std::false_type {};
template <class E, class A>
struct is_vector_of<std::vector<E, A>> : std::true_type {};

/// A list of structs that have a field table.
template <class M>
struct is_struct_list : std::false_type {};
template <class E, class A>
struct is_struct_list<std::vector<E, A>> : std::bool_constant<has_fields_v<E>> {};
template <class M>
inline constexpr bool is_struct_list_v = is_struct_list<M>::value;

template <class M>
inline constexpr bool is_eigen_v = std::is_base_of_v<Eigen::PlainObjectBase<M>, M>;

/// A value-initialised E (Eigen's fixed sizes zeroed, as their default is uninitialised).
template <class E>
E blank() {
  if constexpr (is_eigen_v<E>) {
    if constexpr (E::SizeAtCompileTime != Eigen::Dynamic) return E::Zero();
  }
  return E{};
}

/// Exact equality driven by the tables: every number compared with == (so NaN differs from
/// itself), sizes included; fields marked label() are not compared.
template <class T>
bool same_fields(const T& a, const T& b) {
  if constexpr (is_eigen_v<T>) {
    return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
  } else if constexpr (is_vector_of<T>::value) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (!same_fields(a[k], b[k])) return false;
    return true;
  } else if constexpr (has_fields_v<T>) {
    bool same = true;
    for_each_field<T>([&](const auto& f) {
      if (same && f.rule.compared) same = same_fields(a.*(f.member), b.*(f.member));
    });
    return same;
  } else {
    return a == b;
  }
}

}  // namespace uvms
