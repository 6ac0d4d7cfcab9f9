#pragma once
/// @file
/// Attributes of the plain-data classes (ChainParameters, BodyParameters, ControllerConfig,
/// Scenario, FaultConfig, State, ...), bound by one rule so that a write through an attribute
/// is never lost without a word (the module docstring states it for users):
///
/// - a struct attribute (cs.controller, p.vehicle) is a live view of the owner's member: writes
///   through it change the owner, and the view keeps the owner alive (reference_internal);
///   assigning the attribute copies the value into the owner;
/// - a list attribute (p.links, cfg.bodies, cfg.theta_hat0) is a live sequence view, ListView:
///   p.links[0] is a live view of the element, p.links[0] = b copies b into it, and its length
///   changes only by assigning a whole list. Replacing the list (or the struct that holds it)
///   detaches the element views taken before, which keep the old values, as Python objects
///   taken from a list that is then replaced do: their memory is handed to them, so none of
///   them ever dangles;
/// - an array attribute (cs.faults.current_step_W, x.q) is a read-only NumPy copy: an in-place
///   write (a[0] = 1, a += 1) raises ValueError, assign the whole array instead. A view would
///   dangle once the attribute's length changes, and a writable copy drops the write silently.
///
/// field(cls, name, &T::member, doc) chooses the rule from the member's type; bind_fields(cls)
/// binds every field of T's table (uvms/fields.hpp), so that a field added to a struct's table
/// is a Python attribute with no edit here.

#include <pybind11/typing.h>

#include <cstddef>
#include <initializer_list>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "bind_util.hpp"
#include "uvms/fields.hpp"

namespace uvms {
struct ChainParameters;
struct ControllerConfig;
struct Scenario;
struct ThrusterLayout;
struct ThrusterConfig;
}  // namespace uvms

namespace uvms::bind {

template <class M>
struct is_std_vector : std::false_type {};
template <class E, class A>
struct is_std_vector<std::vector<E, A>> : std::true_type {};

/// A plain Eigen matrix or vector (Vector3, Matrix6, VectorX, ...).
template <class M>
inline constexpr bool is_eigen_plain_v = std::is_base_of_v<Eigen::PlainObjectBase<M>, M>;

/// A read-only NumPy copy of an Eigen value: an in-place write raises ValueError.
template <class Derived>
py::array_t<double> readonly_array(const Eigen::MatrixBase<Derived>& v) {
  using Plain = typename Derived::PlainObject;
  auto a = py::reinterpret_steal<py::array_t<double>>(
      py::detail::make_caster<Plain>::cast(Plain(v), py::return_value_policy::move, py::handle()));
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// An array-like value as the Eigen type M, shape checked (ValueError naming `field`); values
/// are not checked here (the model or the validate() of the owner reports them).
template <class M>
M eigen_from(const ArrayD& a, const std::string& field) {
  constexpr int R = M::RowsAtCompileTime;
  constexpr int C = M::ColsAtCompileTime;
  if constexpr (C == 1 && R == Eigen::Dynamic) {
    return to_vectorx(a, field, -1, Finite::Allow);
  } else if constexpr (C == 1) {
    return to_vector<R>(a, field, Finite::Allow);
  } else {
    static_assert(R != Eigen::Dynamic && C != Eigen::Dynamic, "eigen_from: a fixed-size matrix");
    return to_matrix<R, C>(a, field, Finite::Allow);
  }
}

/// Hands the elements of `v` to the Python views of them that are alive, if any: `v` is moved
/// (its buffer, element addresses unchanged) into a holder that those views keep alive, and
/// left empty. Called before anything that replaces `v`, so that no view ever dangles.
template <class E>
void retire_views(std::vector<E>& v) {
  if constexpr (!is_eigen_plain_v<E>) {  // arrays are copies: no views of them exist
    const py::detail::type_info* type = py::detail::get_type_info(typeid(E));
    if (type == nullptr) return;
    std::vector<py::handle> views;
    for (E& e : v)
      if (py::handle h = py::detail::get_object_handle(&e, type)) views.push_back(h);
    if (views.empty()) return;
    auto* holder = new std::vector<E>(std::move(v));
    py::capsule keep(holder, [](void* p) { delete static_cast<std::vector<E>*>(p); });
    for (py::handle h : views) py::detail::keep_alive_impl(h, keep);
    v.clear();
  }
}

/// retire_views() on every list inside a struct about to be replaced (no-op: no lists).
template <class M>
void retire_members(M&) {}
// the structs that hold lists (defined in bind_control.cpp, where their setters are bound)
void retire_members(ChainParameters& p);
void retire_members(ControllerConfig& c);
void retire_members(Scenario& sc);
void retire_members(ThrusterLayout& l);  // bind_thrusters.cpp
void retire_members(ThrusterConfig& c);  // bind_thrusters.cpp

/// A live view of a std::vector member of a Python-owned object (see the file comment).
template <class E>
class ListView {
 public:
  ListView(py::object owner, std::vector<E>* v, std::string field)
      : owner_(std::move(owner)), v_(v), field_(std::move(field)) {}

  [[nodiscard]] std::size_t size() const { return v_->size(); }
  [[nodiscard]] std::vector<E>& vec() const { return *v_; }
  [[nodiscard]] const std::string& field() const { return field_; }

  /// Index i (negative from the end) checked; IndexError naming the field otherwise.
  [[nodiscard]] std::size_t index(py::ssize_t i) const {
    const auto n = static_cast<py::ssize_t>(v_->size());
    const py::ssize_t k = i < 0 ? i + n : i;
    if (k < 0 || k >= n)
      throw py::index_error(field_ + "[" + std::to_string(i) + "]: index out of range (" +
                            std::to_string(n) + " entries)");
    return static_cast<std::size_t>(k);
  }

 private:
  py::object owner_;  ///< keeps the object holding *v_ alive
  std::vector<E>* v_;
  std::string field_;  ///< "ChainParameters.links", for messages
};

/// Binds ListView<E> as the Python class `name` (once per element type).
template <class E>
void bind_list_view(py::module_& m, const char* name, const char* elem) {
  using LV = ListView<E>;
  constexpr bool kArray = is_eigen_plain_v<E>;
  const std::string doc =
      std::string("A live view of a list of ") + elem + " inside its owner: view[i] " +
      (kArray ? "is a read-only copy (assign view[i] = a to change it)"
              : "is a live view of the element, writes through it change the owner") +
      "; view[i] = value copies value into the owner; len, iteration, slices (lists of "
      "items) and == with a sequence as a list. The length changes only by assigning a whole "
      "list to the attribute; copy() gives a list of independent copies.";
  py::class_<LV> cls(m, name, doc.c_str());
  // `self` is the ListView's own Python object: the element views keep it (and so the owner)
  // alive
  auto item = [](const py::object& self, std::size_t k) -> py::object {
    LV& lv = self.cast<LV&>();
    if constexpr (kArray) {
      return readonly_array(lv.vec()[k]);
    } else {
      return py::cast(&lv.vec()[k], py::return_value_policy::reference_internal, self);
    }
  };
  auto items = [item](const py::object& self) {
    py::list out;
    const std::size_t n = self.cast<LV&>().size();
    for (std::size_t k = 0; k < n; ++k) out.append(item(self, k));
    return out;
  };
  using Item = std::conditional_t<kArray, py::array_t<double>, E>;
  cls.def("__len__", &LV::size);
  if constexpr (kArray) {
    cls.def(
        "__getitem__",
        [](const LV& lv, py::ssize_t i) { return readonly_array(lv.vec()[lv.index(i)]); },
        py::arg("i"));
  } else {
    cls.def(
        "__getitem__", [](LV& lv, py::ssize_t i) -> E& { return lv.vec()[lv.index(i)]; },
        py::arg("i"), py::return_value_policy::reference_internal);
  }
  cls.def(
         "__getitem__",
         [items](const py::object& self, const py::slice& s) {
           const py::list all = items(self);
           return py::reinterpret_borrow<py::typing::List<Item>>(py::list(all[s]));
         },
         py::arg("s"))
      .def("__iter__",
           [items](const py::object& self) {
             return py::reinterpret_borrow<py::typing::Iterator<Item>>(py::iter(items(self)));
           })
      .def(
          "copy",
          [](const LV& lv) {
            py::typing::List<E> out;
            for (const E& e : lv.vec()) out.append(py::cast(E(e)));
            return out;
          },
          "A list of independent copies of the elements.")
      .def("__repr__",
           [items](const py::object& self) { return std::string(py::repr(items(self))); })
      .def("__eq__", [items](const py::object& self, const py::object& other) -> py::object {
        if (!py::isinstance<py::sequence>(other) || py::isinstance<py::str>(other))
          return py::reinterpret_borrow<py::object>(Py_NotImplemented);
        const auto seq = py::reinterpret_borrow<py::sequence>(other);
        const py::list mine = items(self);
        if (seq.size() != mine.size()) return py::bool_(false);
        for (std::size_t k = 0; k < mine.size(); ++k) {
          const py::object a = mine[k];
          const py::object b = seq[k];
          const bool same =
              kArray ? py::module_::import("numpy").attr("array_equal")(a, b).cast<bool>()
                     : a.equal(b);
          if (!same) return py::bool_(false);
        }
        return py::bool_(true);
      });
  cls.attr("__hash__") = py::none();
  if constexpr (kArray) {
    cls.def(
        "__setitem__",
        [](LV& lv, py::ssize_t i, const ArrayD& a) {
          const std::size_t k = lv.index(i);
          lv.vec()[k] = eigen_from<E>(a, lv.field() + "[" + std::to_string(k) + "]");
        },
        py::arg("i"), py::arg("value"));
  } else {
    cls.def(
        "__setitem__", [](LV& lv, py::ssize_t i, const E& e) { lv.vec()[lv.index(i)] = e; },
        py::arg("i"), py::arg("value"));
  }
}

/// copy(), __copy__ and __deepcopy__: an independent copy, for a value to change apart from its
/// owner (attributes are views of it).
template <class T>
void def_copy(py::class_<T>& cls) {
  cls.def(
         "copy", [](const T& o) { return T(o); },
         "An independent copy (struct and list attributes are views of their owner).")
      .def("__copy__", [](const T& o) { return T(o); })
      .def(
          "__deepcopy__", [](const T& o, const py::dict&) { return T(o); }, py::arg("memo"));
}

/// The attribute `name` of member pm, bound by the rule of its type (see the file comment).
template <class T, class M>
void field(py::class_<T>& cls, const char* name, M T::*pm, const char* doc) {
  const std::string path = std::string(py::str(cls.attr("__name__"))) + "." + name;
  if constexpr (is_eigen_plain_v<M>) {
    cls.def_property(
        name, [pm](const T& o) { return readonly_array(o.*pm); },
        [pm, path](T& o, const ArrayD& a) { o.*pm = eigen_from<M>(a, path); }, doc);
  } else if constexpr (is_std_vector<M>::value) {
    using E = typename M::value_type;
    cls.def_property(
        name,
        [pm, path](const py::object& self) {
          return ListView<E>(self, &(self.cast<T&>().*pm), path);
        },
        [pm](T& o, M v) {
          retire_views(o.*pm);
          o.*pm = std::move(v);
        },
        doc);
  } else if constexpr (std::is_class_v<M> && !std::is_same_v<M, std::string>) {
    // def_property returns references with reference_internal: a live view of the member
    cls.def_property(
        name, [pm](T& o) -> M& { return o.*pm; },
        [pm](T& o, M v) {
          retire_members(o.*pm);
          o.*pm = std::move(v);
        },
        doc);
  } else {
    cls.def_property(
        name, [pm](const T& o) -> M { return o.*pm; }, [pm](T& o, const M& v) { o.*pm = v; }, doc);
  }
}

/// The Python docstring of a table field: its description, then how the attribute behaves.
template <class F>
std::string field_doc(const F& f) {
  using M = typename F::Member;
  std::string d = f.doc;
  if (!d.empty() && d[0] >= 'a' && d[0] <= 'z') d[0] = static_cast<char>(d[0] - 'a' + 'A');
  if (!d.empty() && d.back() != '.') d += '.';
  if constexpr (is_eigen_plain_v<M>) {
    d += " A read-only copy: assign a whole array.";
  } else if constexpr (is_std_vector<M>::value) {
    d += " A live list view: assign a whole list to change its length.";
  } else if constexpr (std::is_class_v<M> && !std::is_same_v<M, std::string>) {
    d += " A live view: writes through it change this object.";
  }
  return d;
}

/// Every field of T's table as an attribute (by field(); `lambda` becomes `lambda_`, a Python
/// keyword otherwise), but those in `skip`, which the caller binds itself.
template <class T>
void bind_fields(py::class_<T>& cls, std::initializer_list<const char*> skip = {}) {
  uvms::for_each_field<T>([&](const auto& f) {
    for (const char* s : skip)
      if (std::string(s) == f.name) return;
    std::string name = f.rule.attribute ? f.rule.attribute : f.name;
    if (name == "lambda") name += "_";
    field(cls, name.c_str(), f.member, field_doc(f).c_str());
  });
}

}  // namespace uvms::bind
