#pragma once
/// @file bind.hpp
/// Shared pieces of the Python module (docs/python.md): the wrapped objects, numpy conversions
/// and the rule for long calls (the GIL released, progress callbacks and Ctrl-C checked with the
/// GIL re-acquired).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/ldi.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::python {
namespace py = pybind11;

/// A loaded problem (shared: designs and graph views keep it alive).
struct PyProblem {
  std::shared_ptr<const graph::Problem> problem;
};

/// A design: the artifact and, when designed in this process, the Jacobian polytope vertices.
struct PyDesign {
  core::DesignArtifact artifact;
  std::vector<design::NodeLdi> ldi;  ///< empty for a loaded DESIGN.json
  std::string summary;               ///< design table and tube-set summary (empty when loaded)
  std::vector<std::string> warnings;
};

/// A reference (REF.csv) with the planner's information when it came from plan().
struct PyReference {
  core::Reference reference;
  std::string status = "loaded";
  std::string message;
  std::vector<std::string> warnings;
  std::vector<int> certified;
  double plan_seconds = 0.0, refine_seconds = 0.0, max_dynamics_residual = 0.0;
};

/// Raised by C++ code when a Python progress callback raised or Ctrl-C was pressed.
struct Interrupted : std::exception {
  [[nodiscard]] const char* what() const noexcept override { return "interrupted"; }
};

/// Runs a long C++ call with the GIL released. poll() is the progress path: from any thread it
/// re-acquires the GIL, calls the Python callback (if any), checks for signals (main thread) and,
/// on a Python error or KeyboardInterrupt, aborts the C++ work with Interrupted; run() then
/// re-raises that Python error.
class LongCall {
 public:
  explicit LongCall(py::object callback = py::none())
      : callback_(std::move(callback)), main_thread_(std::this_thread::get_id()) {}
  ~LongCall() {
    py::gil_scoped_acquire gil;
    callback_ = py::none();
    error_.reset();
  }
  LongCall(const LongCall&) = delete;
  LongCall& operator=(const LongCall&) = delete;

  /// Progress message `text` (may be empty: only the Ctrl-C check). Called without the GIL.
  void poll(const std::string& text) {
    if (aborted_.load()) throw Interrupted{};
    py::gil_scoped_acquire gil;
    try {
      if (!text.empty() && !callback_.is_none()) callback_(text);
      if (std::this_thread::get_id() == main_thread_ && PyErr_CheckSignals() != 0) throw py::error_already_set();
    } catch (py::error_already_set& e) {
      std::lock_guard<std::mutex> lock(mu_);
      if (!error_) error_ = std::make_unique<py::error_already_set>(std::move(e));
      aborted_ = true;
      throw Interrupted{};
    }
  }
  /// The poll path as a std::function (for the libraries' progress hooks).
  [[nodiscard]] std::function<void(const std::string&)> hook() {
    return [this](const std::string& s) { poll(s); };
  }

  template <class F>
  auto run(F&& work) -> decltype(work()) {
    try {
      py::gil_scoped_release nogil;
      return work();
    } catch (const Interrupted&) {
      // The GIL is held again here (nogil is gone).
      if (error_) {
        py::error_already_set e = *error_;
        error_.reset();
        throw e;
      }
      throw;
    }
  }

 private:
  py::object callback_;
  std::thread::id main_thread_;
  std::atomic<bool> aborted_{false};
  std::mutex mu_;
  std::unique_ptr<py::error_already_set> error_;
};

/// One lock for every call that may run Ipopt (planning, missions, Monte-Carlo, studies): Ipopt
/// 3.11 is not thread-safe (the planning library also holds its own lock around each solve).
std::mutex& planningMutex();

// numpy helpers -------------------------------------------------------------------------------

/// Rows of `rows` (each of size `cols`) as a (len, cols) float64 array.
py::array_t<double> stack(const std::vector<VectorXd>& rows, Index cols);
py::array_t<double> vec(const std::vector<double>& v);
py::array_t<int> ivec(const std::vector<int>& v);
/// Box as a (dim, 2) array of [lower, upper] rows.
py::array_t<double> box(const core::Box& b);
py::dict boxDict(const core::Box& b);
py::dict polytope(const core::HPolytope& p);
/// Python's json.loads(text).
py::object jsonLoads(const std::string& text);

// Accepting either an object or a path.
std::shared_ptr<const graph::Problem> problemArg(const py::object& o);
std::shared_ptr<const PyDesign> designArg(const py::object& o);  ///< nullptr for None
core::Reference referenceArg(const py::object& o, const core::DesignArtifact* names);

void bindErrors(py::module_& m);
void bindProblemDesign(py::module_& m);
void bindRun(py::module_& m);

}  // namespace tubewalk::python
