// The extension module spot._core: exceptions, version, SIMD dispatch, and
// the registration of the kernels, the planner and the simulator (spot.sim).
#include <pybind11/pybind11.h>

#include "python/src/common.hpp"
#include "spot/dispatch.hpp"
#include "spot/error.hpp"
#include "spot/version.hpp"
#include "tools/common/build_info.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "SPOT kernels: observation-aware UAV planning (C++ library bindings). See docs/python.md.";
  // spot::InvalidArgument → spot.InvalidArgument, a ValueError subclass
  // carrying the C++ message.
  py::register_exception<spot::InvalidArgument>(m, "InvalidArgument", PyExc_ValueError);

  m.def(
      "version", [] { return std::string(spot::version()); },
      "The library version (spot::version(), the CMake project version), e.g. '0.1.0'.");
  m.def(
      "build_info",
      [] {
        const spot::tools::BuildInfo& b = spot::tools::build_info();
        py::dict d;
        d["version"] = spot::version();
        d["commit"] = b.commit;
        d["dirty"] = b.dirty;
        d["compiler"] = b.compiler;
        d["build_type"] = b.build_type;
        d["flags"] = b.flags;
        return d;
      },
      "Commit, compiler, build type and flags of this build, as a dict.");
  m.def("available_targets", &spot::available_targets,
        "Names of the SIMD targets this build contains that this CPU can run, best first.");
  m.def("set_target", &spot::set_target, py::arg("name"),
        "Pins the vectorized kernels to one of available_targets() or 'best'. "
        "Raises spot.InvalidArgument for an unknown name.");
  m.def("current_target", &spot::current_target,
        "The SIMD target the next vectorized kernel call uses.");
  m.def("set_num_threads", &spot::set_num_threads, py::arg("threads"),
        "Number of OpenMP threads of the kernels (results are identical for every count).");
  m.def("num_threads", &spot::num_threads, "Number of OpenMP threads the kernels use.");

  spot::py_bind::bind_kernels(m);
  spot::py_bind::bind_planner(m);
  py::module_ sim = m.def_submodule(
      "sim", "The closed-loop simulator (tools/sim): scenarios, trials, evaluations.");
  spot::py_bind::bind_sim(sim);
}
