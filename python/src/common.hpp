// Shared helpers of the Python bindings (python/src/*.cc): argument checks
// that turn numpy arrays into spot::GridView without copying, record arrays
// into std::vector, parameter-struct classes with keyword constructors, and a
// mutex wrapper for workspace objects used with the GIL released.
//
// Rules (docs/python.md, "Errors"):
//   * grids are 2-D float32 numpy arrays of shape (ny, nx), array[j, i] =
//     cell (i, j), with contiguous rows (C-contiguous, or a row slice of one:
//     strides (k·4, 4) with k >= nx); they are never converted or copied;
//   * None, a non-array or a wrong dtype → TypeError naming the argument;
//     a wrong shape, non-contiguous rows, a read-only output → ValueError
//     (spot.InvalidArgument) naming the argument;
//   * record arrays (obstacles, detections, centres) are inputs only and are
//     copied into C++ structs, so any numeric array-like is accepted.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "spot/error.hpp"
#include "spot/grid.hpp"

namespace spot::py_bind {

namespace py = pybind11;

// Names are string_views so that the checks allocate nothing unless they fail.
[[noreturn]] inline void type_error(std::string_view name, const std::string& what) {
  throw py::type_error(std::string(name) + ": " + what);
}
[[noreturn]] inline void value_error(std::string_view name, const std::string& what) {
  throw spot::InvalidArgument(std::string(name) + ": " + what);
}

inline std::string describe(const py::handle& obj) {
  if (obj.is_none()) return "None";
  if (py::isinstance<py::array>(obj)) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    return "numpy array of dtype " + std::string(py::str(a.dtype()));
  }
  return std::string(py::str(py::type::handle_of(obj).attr("__name__")));
}

// A checked float32 array: keeps a reference to the numpy array (so its
// buffer outlives a call that releases the GIL) and exposes its memory.
struct F32Array {
  py::array array;
  float* data = nullptr;
  std::ptrdiff_t row_stride = 0;       // floats (2-D only)
  std::array<py::ssize_t, 2> shape{};  // the first ndim entries are used
};

// A float32 array of `ndim` dimensions whose last axis is contiguous (and
// whose rows are `row_stride` floats apart, row_stride >= shape[-1]).
inline F32Array f32_array(const py::handle& obj, std::string_view name, int ndim, bool writable) {
  const char* want =
      ndim == 2 ? "a float32 numpy array of shape (ny, nx)" : "a 1-D float32 numpy array";
  if (!py::isinstance<py::array>(obj))
    type_error(name, std::string("expected ") + want + ", got " + describe(obj));
  F32Array out;
  out.array = py::reinterpret_borrow<py::array>(obj);
  const py::array& a = out.array;
  if (!a.dtype().is(py::dtype::of<float>()))
    type_error(name, std::string("expected ") + want + ", got dtype " +
                         std::string(py::str(a.dtype())) +
                         " (convert explicitly, e.g. a.astype(numpy.float32))");
  if (a.ndim() != ndim)
    value_error(name, std::string("expected ") + want + ", got " + std::to_string(a.ndim()) +
                          " dimension(s)");
  for (int d = 0; d < ndim; ++d) out.shape[static_cast<std::size_t>(d)] = a.shape(d);
  const py::ssize_t item = static_cast<py::ssize_t>(sizeof(float));
  const py::ssize_t last = out.shape[static_cast<std::size_t>(ndim - 1)];
  if (last > 1 && a.strides(ndim - 1) != item)
    value_error(name,
                "elements of a row must be contiguous (C-contiguous array expected; got strides " +
                    std::string(py::str(
                        py::cast(std::vector<py::ssize_t>(a.strides(), a.strides() + ndim)))) +
                    "; use numpy.ascontiguousarray)");
  if (ndim == 2) {
    const py::ssize_t s0 = a.strides(0);
    if (out.shape[0] > 1 && (s0 < 0 || s0 % item != 0 || s0 / item < last))
      value_error(
          name,
          "rows must be contiguous and ascending (C-contiguous array expected; got row stride " +
              std::to_string(s0) + " bytes; use numpy.ascontiguousarray)");
    out.row_stride = out.shape[0] > 1 ? s0 / item : last;
    if (out.row_stride < 1) out.row_stride = 1;
  }
  if (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(float) != 0)
    value_error(name, "data is not aligned to 4 bytes");
  if (writable) {
    if (!a.writeable()) value_error(name, "array is read-only (an output is written in place)");
    out.data = static_cast<float*>(out.array.mutable_data());
  } else {
    out.data = const_cast<float*>(static_cast<const float*>(a.data()));
  }
  return out;
}

// Geometry of a grid argument: shape from the array, origin and resolution
// from the keywords.
inline GridGeometry geometry_of(const F32Array& a, std::pair<double, double> origin,
                                double resolution) {
  GridGeometry g;
  g.origin_x = origin.first;
  g.origin_y = origin.second;
  g.resolution = resolution;
  g.ny = static_cast<int>(a.shape[0] > kMaxGridSide ? kMaxGridSide + 1 : a.shape[0]);
  g.nx = static_cast<int>(a.shape[1] > kMaxGridSide ? kMaxGridSide + 1 : a.shape[1]);
  g.validate();
  return g;
}

struct GridArg {
  F32Array a;
  GridView view;
};

inline GridArg grid_arg(const py::handle& obj, std::string_view name, bool writable,
                        std::pair<double, double> origin, double resolution) {
  GridArg g{f32_array(obj, name, 2, writable), {}};
  try {
    g.view = GridView(g.a.data, g.a.row_stride, geometry_of(g.a, origin, resolution));
  } catch (const spot::InvalidArgument& e) {
    value_error(name, e.what());
  }
  return g;
}

inline void require_same_shape(const GridArg& a, std::string_view an, const GridArg& b,
                               std::string_view bn) {
  if (a.view.nx() != b.view.nx() || a.view.ny() != b.view.ny())
    value_error(bn, "shape (" + std::to_string(b.view.ny()) + ", " + std::to_string(b.view.nx()) +
                        ") differs from " + std::string(an) + "'s (" + std::to_string(a.view.ny()) +
                        ", " + std::to_string(a.view.nx()) + ")");
}

// Whether the memory of two grids intersects (byte ranges first .. last cell).
inline bool overlaps(const GridArg& a, const GridArg& b) {
  if (a.view.empty() || b.view.empty()) return false;
  const auto range = [](const GridArg& g) {
    const float* first = g.view.data();
    const float* last = g.view.row(g.view.ny() - 1) + g.view.nx();
    return std::make_pair(reinterpret_cast<std::uintptr_t>(first),
                          reinterpret_cast<std::uintptr_t>(last));
  };
  const auto [a0, a1] = range(a);
  const auto [b0, b1] = range(b);
  return a0 < b1 && b0 < a1;
}

inline bool same_grid(const GridArg& a, const GridArg& b) {
  return a.view.data() == b.view.data() && a.view.stride() == b.view.stride();
}

// A Python value converted to T, or TypeError naming the argument.
template <class T>
T cast_arg(const py::handle& obj, std::string_view name, const char* expected) {
  try {
    return obj.cast<T>();
  } catch (const py::cast_error&) {
    type_error(name, std::string("expected ") + expected + ", got " + describe(obj));
  }
}

// A new zero-filled C-contiguous float32 array of shape (ny, nx).
inline py::array_t<float> new_grid(int ny, int nx) {
  py::array_t<float> a({static_cast<py::ssize_t>(ny), static_cast<py::ssize_t>(nx)});
  std::fill(a.mutable_data(), a.mutable_data() + a.size(), 0.0f);
  return a;
}

// `out` if given (checked, written in place), else a new array shaped like `like`.
inline GridArg out_grid(const py::handle& out, std::string_view name, const GridView& like) {
  const GridGeometry& g = like.geometry();
  if (out.is_none()) {
    py::array_t<float> a = new_grid(g.ny, g.nx);
    return grid_arg(a, name, true, {g.origin_x, g.origin_y}, g.resolution);
  }
  GridArg r = grid_arg(out, name, true, {g.origin_x, g.origin_y}, g.resolution);
  if (r.view.nx() != g.nx || r.view.ny() != g.ny)
    value_error(name, "shape (" + std::to_string(r.view.ny()) + ", " + std::to_string(r.view.nx()) +
                          ") must be (" + std::to_string(g.ny) + ", " + std::to_string(g.nx) + ")");
  return r;
}

// Copy of a grid view into a new C-contiguous array.
inline py::array_t<float> copy_grid(ConstGridView v) {
  py::array_t<float> a = new_grid(v.ny(), v.nx());
  float* d = a.mutable_data();
  for (int j = 0; j < v.ny(); ++j)
    for (int i = 0; i < v.nx(); ++i) d[static_cast<std::ptrdiff_t>(j) * v.nx() + i] = v(i, j);
  return a;
}

// An (n, k) float64 matrix from any numeric array-like (a copy; inputs only).
// Accepts an empty sequence as (0, k).
inline py::array_t<double, py::array::c_style | py::array::forcecast> f64_rows(
    const py::handle& obj, const std::string& name, int min_cols, int max_cols,
    const std::string& layout) {
  if (obj.is_none()) type_error(name, "expected an array of shape (n, " + layout + "), got None");
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) {
    PyErr_Clear();
    type_error(name, "expected a numeric array of shape (n, " + layout + "), got " + describe(obj));
  }
  if (a.ndim() == 1 && a.shape(0) == 0)
    return py::array_t<double, py::array::c_style | py::array::forcecast>(
        std::vector<py::ssize_t>{0, static_cast<py::ssize_t>(max_cols)});
  if (a.ndim() != 2 || a.shape(1) < min_cols || a.shape(1) > max_cols)
    value_error(name, "expected shape (n, " + layout + "), got " +
                          std::string(py::str(py::cast(
                              std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))));
  return a;
}

// A float64 vector from any numeric array-like (a copy; inputs only).
inline std::vector<double> f64_vector(const py::handle& obj, const std::string& name) {
  if (obj.is_none()) type_error(name, "expected a 1-D numeric array, got None");
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) {
    PyErr_Clear();
    type_error(name, "expected a 1-D numeric array, got " + describe(obj));
  }
  if (a.ndim() != 1)
    value_error(name, "expected a 1-D array, got " + std::to_string(a.ndim()) + " dimension(s)");
  return std::vector<double>(a.data(), a.data() + a.size());
}

// Records: either a sequence of bound structs T or an (n, k) array whose
// columns are filled by `from_row` (which gets the row and its length).
template <class T, class FromRow>
std::vector<T> records(const py::handle& obj, const std::string& name, int min_cols, int max_cols,
                       const std::string& layout, FromRow from_row) {
  std::vector<T> out;
  if (obj.is_none())
    type_error(name, "expected a list of " +
                         std::string(py::str(py::type::of<T>().attr("__name__"))) +
                         " or an array of shape (n, " + layout + "), got None");
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    const auto seq = py::reinterpret_borrow<py::sequence>(obj);
    bool all_structs = seq.size() > 0;
    for (const py::handle item : seq) all_structs = all_structs && py::isinstance<T>(item);
    if (all_structs) {
      for (const py::handle item : seq) out.push_back(item.cast<T>());
      return out;
    }
  } else if (py::isinstance<T>(obj)) {
    out.push_back(obj.cast<T>());
    return out;
  }
  const auto a = f64_rows(obj, name, min_cols, max_cols, layout);
  const int k = static_cast<int>(a.shape(1));
  for (py::ssize_t r = 0; r < a.shape(0); ++r) out.push_back(from_row(a.data(r, 0), k));
  return out;
}

// A workspace object with the mutex that serialises calls made with the GIL
// released (two Python threads sharing one workspace wait for each other).
template <class T>
struct Guarded {
  Guarded() = default;
  template <class A0, class... A>
  requires(!std::is_same_v<std::decay_t<A0>, Guarded>) explicit Guarded(A0&& a0, A&&... a)
      : value(std::forward<A0>(a0), std::forward<A>(a)...) {}
  Guarded(const Guarded&) = delete;
  Guarded& operator=(const Guarded&) = delete;
  T value;
  std::mutex mutex;
};

// Locks a workspace's mutex from code that holds the GIL: waits with the GIL
// released, so a thread that holds the mutex and needs the GIL cannot
// deadlock with it. (Every mutex is taken either this way or inside a
// gil_scoped_release.)
inline std::unique_lock<std::mutex> lock_released(std::mutex& m) {
  std::unique_lock<std::mutex> lock(m, std::defer_lock);
  if (!lock.try_lock()) {
    py::gil_scoped_release release;
    lock.lock();
  }
  return lock;
}

// Parameter structs: keyword constructor, field list, __repr__, to_dict().
template <class T>
class Params {
 public:
  Params(py::module_& m, const char* name, const char* doc) : cls_(m, name, doc), name_(name) {}
  template <class M>
  Params& rw(const char* field, M T::*member, const char* doc) {
    cls_.def_readwrite(field, member, doc);
    fields_.emplace_back(field);
    return *this;
  }
  template <class F>
  Params& def(const char* n, F&& f, const char* doc) {
    cls_.def(n, std::forward<F>(f), doc);
    return *this;
  }
  py::class_<T>& cls() { return cls_; }
  py::class_<T>& done() {
    const std::vector<std::string> fields = fields_;
    const std::string name = name_;
    cls_.attr("_fields") = py::tuple(py::cast(fields));
    cls_.def(
        py::init([fields, name](const py::kwargs& kw) {
          T t{};
          py::object self = py::cast(&t, py::return_value_policy::reference);
          for (const auto& item : kw) {
            const std::string key = py::str(item.first);
            if (std::find(fields.begin(), fields.end(), key) == fields.end())
              throw py::type_error(name + ": unknown field '" + key + "'");
            py::setattr(self, item.first, item.second);
          }
          return t;
        }),
        ("Keyword constructor: " + name + "(field=value, ...); unset fields keep the C++ defaults.")
            .c_str());
    cls_.def("__repr__", [name](const py::object& self) {
      std::string s = name + "(";
      bool first = true;
      for (const py::handle f : self.attr("_fields")) {
        if (!first) s += ", ";
        first = false;
        s += std::string(py::str(f)) + "=" + std::string(py::repr(self.attr(f)));
      }
      return s + ")";
    });
    cls_.def(
        "to_dict",
        [](const py::object& self) {
          py::dict d;
          for (const py::handle f : self.attr("_fields")) {
            py::object v = self.attr(f);
            if (py::hasattr(v, "_fields") && py::hasattr(v, "to_dict")) v = v.attr("to_dict")();
            d[f] = v;
          }
          return d;
        },
        "The fields as a dict (nested parameter structs as dicts).");
    return cls_;
  }

 private:
  py::class_<T> cls_;
  std::string name_;
  std::vector<std::string> fields_;
};

// Registration functions of the translation units.
void bind_kernels(py::module_& m);
void bind_planner(py::module_& m);
void bind_sim(py::module_& m);

}  // namespace spot::py_bind
