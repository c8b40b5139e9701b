// The `tubewalk._tubewalk` extension (docs/python.md): errors, numpy helpers and the module.
#include <filesystem>

#include "bind.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::python {

std::mutex& planningMutex() {
  static std::mutex mu;
  return mu;
}

py::array_t<double> stack(const std::vector<VectorXd>& rows, Index cols) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> a({n, static_cast<py::ssize_t>(cols)});
  auto r = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const VectorXd& v = rows[static_cast<std::size_t>(i)];
    for (py::ssize_t j = 0; j < static_cast<py::ssize_t>(cols); ++j)
      r(i, j) = j < static_cast<py::ssize_t>(v.size()) ? v[static_cast<Index>(j)] : 0.0;
  }
  return a;
}

py::array_t<double> vec(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<int> ivec(const std::vector<int>& v) {
  py::array_t<int> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> box(const core::Box& b) {
  const auto n = static_cast<py::ssize_t>(b.dim());
  py::array_t<double> a({n, static_cast<py::ssize_t>(2)});
  auto r = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    r(i, 0) = b.lower[static_cast<Index>(i)];
    r(i, 1) = b.upper[static_cast<Index>(i)];
  }
  return a;
}

py::dict boxDict(const core::Box& b) {
  py::dict d;
  d["lower"] = b.lower;
  d["upper"] = b.upper;
  return d;
}

py::dict polytope(const core::HPolytope& p) {
  py::dict d;
  d["H"] = p.H;
  d["h"] = p.h;
  return d;
}

py::object jsonLoads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

void bindErrors(py::module_& m) {
  // tubewalk.InputError(ValueError): str(e) is `FILE:LINE: field: value: rule`; attributes file,
  // line (0: unknown), field, value, rule.
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Bad user input (problem, mission, design or reference file, or an argument): str(e) is the CLI's one line "
      "'FILE:LINE: field: value: rule'; attributes file, line (0 when unknown), field, value, rule.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object inst = py::handle(input_error.ptr())(e.what());
      inst.attr("file") = e.file();
      inst.attr("line") = e.line();
      inst.attr("field") = e.field();
      inst.attr("value") = e.value();
      inst.attr("rule") = e.rule();
      PyErr_SetObject(input_error.ptr(), inst.ptr());
    }
  });
}

}  // namespace tubewalk::python

PYBIND11_MODULE(_tubewalk, m) {
  namespace tp = tubewalk::python;
  m.doc() = "tubewalk: certified gain-scheduled tube MPC along reference walks (docs/python.md)";
  m.attr("__version__") = TUBEWALK_VERSION;
  tp::bindErrors(m);
  tp::bindProblemDesign(m);
  tp::bindRun(m);
}
