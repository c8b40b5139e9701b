// References (plan, load_reference, Reference), closed loops (simulate, TubeMpc, Plant) and the
// missions library (mission, montecarlo, study: the CLI's code paths, outputs in a directory).
#include <sstream>

#include "bind.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/design/envelope_study.hpp"
#include "tubewalk/design/study.hpp"
#include "tubewalk/missions/mission_run.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/planner.hpp"
#include "tubewalk/runtime/mpc.hpp"
#include "tubewalk/runtime/plant.hpp"
#include "tubewalk/runtime/simulator.hpp"

namespace tubewalk::python {
namespace {

std::string pathOf(const py::object& o) { return py::str(py::module_::import("os").attr("fspath")(o)); }

py::dict referenceDict(const core::Reference& r) {
  py::dict d;
  d["t"] = vec(r.t);
  d["x_ref"] = stack(r.x, static_cast<Index>(r.state_names.size()));
  d["u_ref"] = stack(r.u, static_cast<Index>(r.input_names.size()));
  d["node"] = ivec(r.node);
  d["state_names"] = r.state_names;
  d["input_names"] = r.input_names;
  return d;
}

/// The SimulationLog as the columns of log.csv (numpy arrays; status words as lists of str).
py::dict logDict(const runtime::SimulationLog& log) {
  const auto n = static_cast<Index>(log.state_names.size());
  const auto m = static_cast<Index>(log.input_names.size());
  py::dict d;
  d["t"] = vec(log.t);
  d["x"] = stack(log.x, n);
  d["x_ref"] = stack(log.x_ref, n);
  d["u"] = stack(log.u, m);
  d["u_ref"] = stack(log.u_ref, m);
  d["disturbance"] = stack(log.disturbance, n);
  d["node"] = ivec(log.node);
  py::list status, qp;
  for (auto s : log.status) status.append(runtime::toString(s));
  for (auto s : log.qp_status) qp.append(runtime::toString(s));
  d["status"] = status;
  d["qp_status"] = qp;
  d["iterations"] = ivec(log.iterations);
  d["solve_time"] = vec(log.solve_seconds);
  d["state_names"] = log.state_names;
  d["input_names"] = log.input_names;
  d["final_state"] = log.final_state;
  return d;
}

py::dict summaryDict(const runtime::SimulationSummary& s) {
  py::dict d;
  d["samples"] = s.samples;
  d["max_abs_error"] = s.max_abs_error;
  d["final_error"] = s.final_error;
  d["u_min"] = s.u_min;
  d["u_max"] = s.u_max;
  d["optimal"] = s.optimal;
  d["suboptimal"] = s.suboptimal;
  d["fallback"] = s.fallback;
  d["invalid"] = s.invalid;
  d["max_iterations"] = s.max_iterations;
  d["mean_iterations"] = s.mean_iterations;
  d["max_solve_seconds"] = s.max_solve_seconds;
  d["mean_solve_seconds"] = s.mean_solve_seconds;
  return d;
}

/// The plant of `tubewalk simulate` (apps/cli_parse.hpp makePlant): the problem's model and
/// parameters with `coriolis` on | off | problem, RK4 sub-steps, disturbance mode and seed in D.
runtime::Plant makePlant(const graph::Problem& pr, const std::string& coriolis, int substeps,
                         const std::string& disturbance, std::uint64_t seed, double sample_time,
                         const core::Box& input_limits) {
  std::map<std::string, double> params = pr.model->parameters();
  if (coriolis != "problem") {
    if (coriolis != "on" && coriolis != "off") throw InputError("coriolis", coriolis, "must be on, off or problem");
    if (!params.count("coriolis"))
      throw InputError("coriolis", coriolis, "model " + pr.model->name() + " has no coriolis option");
    params["coriolis"] = coriolis == "on" ? 1.0 : 0.0;
  }
  runtime::PlantOptions po;
  po.substeps = substeps;
  po.disturbance = runtime::parseDisturbanceMode(disturbance);
  po.disturbance_box = pr.bounds.disturbance;
  po.seed = seed;
  po.input_limits = input_limits;
  return runtime::Plant(core::makeModel(pr.model->name(), params), sample_time, po);
}

runtime::TubeMpcOptions mpcOptions(const graph::Problem* pr, bool warm_start, int max_iterations, double tolerance) {
  runtime::TubeMpcOptions mo;
  if (pr != nullptr) {
    mo.input_limits = pr->bounds.input_limits;
    mo.state_error_bound = pr->bounds.state_error;
  }
  mo.warm_start = warm_start;
  mo.max_iterations = max_iterations;
  mo.tolerance = tolerance;
  return mo;
}

/// State vector from an array (n) or a {name: value} dict (zeros elsewhere).
VectorXd stateVector(const py::object& o, const std::vector<std::string>& names, const std::string& field) {
  const auto n = static_cast<Index>(names.size());
  if (o.is_none()) return VectorXd::Zero(n);
  if (py::isinstance<py::dict>(o)) {
    VectorXd v = VectorXd::Zero(n);
    for (const auto& kv : o.cast<py::dict>()) {
      const std::string key = py::str(kv.first);
      Index idx = -1;
      for (Index i = 0; i < n; ++i)
        if (names[static_cast<std::size_t>(i)] == key) idx = i;
      if (idx < 0) throw InputError(field, key, "unknown state");
      v[idx] = kv.second.cast<double>();
    }
    return v;
  }
  VectorXd v = o.cast<VectorXd>();
  if (v.size() != n) throw InputError(field, std::to_string(v.size()) + " values", "must have " + std::to_string(n) + " (one per state)");
  return v;
}

class PyTubeMpc {
 public:
  PyTubeMpc(const PyDesign& design, core::Reference ref, const graph::Problem* pr, bool warm_start, int max_iterations,
            double tolerance)
      : mpc_(runtime::Scheduler(design.artifact, ref, "reference"), mpcOptions(pr, warm_start, max_iterations, tolerance)),
        u_(mpc_.scheduler().inputDim()) {}

  py::tuple step(long k, const VectorXd& x) {
    if (x.size() != mpc_.scheduler().stateDim())
      throw InputError("x_meas", std::to_string(x.size()) + " values",
                       "must have " + std::to_string(mpc_.scheduler().stateDim()) + " (one per state)");
    runtime::StepResult r;
    {
      py::gil_scoped_release nogil;
      r = mpc_.step(k, x, u_);
    }
    py::dict info;
    info["status"] = runtime::toString(r.status);
    info["qp_status"] = runtime::toString(r.qp_status);
    info["iterations"] = r.iterations;
    info["node"] = r.node;
    info["saturated"] = r.saturated;
    info["input_error_clamped"] = r.input_error_clamped;
    info["untightened"] = r.untightened;
    info["no_terminal_set"] = r.no_terminal_set;
    info["objective"] = r.objective;
    info["solve_seconds"] = r.solve_seconds;
    info["error"] = mpc_.error();
    const bool usable = r.status == runtime::StepStatus::kOptimal || r.status == runtime::StepStatus::kSuboptimal;
    if (usable) {
      info["x_nominal"] = VectorXd(mpc_.solution().x[0]);
      info["u_nominal"] = VectorXd(mpc_.solution().u[0]);
    }
    return py::make_tuple(VectorXd(u_), info);
  }
  [[nodiscard]] const runtime::TubeMpc& mpc() const { return mpc_; }
  void reset() { mpc_.reset(); }

 private:
  runtime::TubeMpc mpc_;
  VectorXd u_;
};

class PyPlant {
 public:
  explicit PyPlant(runtime::Plant p) : plant_(std::move(p)) {}
  py::tuple step(const VectorXd& x, const VectorXd& u) {
    if (x.size() != plant_.stateDim() || u.size() != plant_.inputDim())
      throw InputError("x, u", std::to_string(x.size()) + ", " + std::to_string(u.size()) + " values",
                       "must have " + std::to_string(plant_.stateDim()) + " and " + std::to_string(plant_.inputDim()));
    VectorXd xn(plant_.stateDim()), ua(plant_.inputDim()), d(plant_.stateDim());
    plant_.step(x, u, xn, &ua, &d);
    return py::make_tuple(xn, ua, d);
  }

 private:
  runtime::Plant plant_;
};

/// Which output files a command wrote: its exit code and what it printed.
py::dict commandResult(int rc, const std::ostringstream& out, const std::ostringstream& err) {
  py::dict d;
  d["exit_code"] = rc;
  d["stdout"] = out.str();
  d["stderr"] = err.str();
  return d;
}

}  // namespace

core::Reference referenceArg(const py::object& o, const core::DesignArtifact* names) {
  if (py::isinstance<PyReference>(o)) return o.cast<const PyReference&>().reference;
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    const std::string path = pathOf(o);
    return names ? core::readReference(path, names->state_names, names->input_names) : core::readReference(path);
  }
  throw py::type_error("expected a tubewalk.Reference or a path to a REF.csv");
}

void bindRun(py::module_& m) {
  static py::exception<std::runtime_error> plan_error(m, "PlanError", PyExc_RuntimeError);
  plan_error.doc() = "plan() found no reference (the CLI's exit code 3): attributes status, message.";

  py::class_<PyReference>(m, "Reference", "A reference with its walk (REF.csv): numpy t, x_ref, u_ref, node.")
      .def_property_readonly("t", [](const PyReference& r) { return vec(r.reference.t); })
      .def_property_readonly("x_ref", [](const PyReference& r) {
        return stack(r.reference.x, static_cast<Index>(r.reference.state_names.size()));
      }, "(N, n) array")
      .def_property_readonly("u_ref", [](const PyReference& r) {
        return stack(r.reference.u, static_cast<Index>(r.reference.input_names.size()));
      }, "(N, m) array")
      .def_property_readonly("node", [](const PyReference& r) { return ivec(r.reference.node); }, "walk sigma(k)")
      .def_property_readonly("state_names", [](const PyReference& r) { return r.reference.state_names; })
      .def_property_readonly("input_names", [](const PyReference& r) { return r.reference.input_names; })
      .def_property_readonly("status", [](const PyReference& r) { return r.status; })
      .def_property_readonly("message", [](const PyReference& r) { return r.message; })
      .def_property_readonly("warnings", [](const PyReference& r) { return r.warnings; })
      .def_property_readonly("certified_cells", [](const PyReference& r) { return r.certified; })
      .def_property_readonly("plan_seconds", [](const PyReference& r) { return r.plan_seconds; })
      .def_property_readonly("refine_seconds", [](const PyReference& r) { return r.refine_seconds; })
      .def_property_readonly("max_dynamics_residual", [](const PyReference& r) { return r.max_dynamics_residual; })
      .def("to_dict", [](const PyReference& r) { return referenceDict(r.reference); })
      .def("to_csv", [](const PyReference& r) { return core::toCsv(r.reference); }, "REF.csv text")
      .def("save", [](const PyReference& r, const py::object& path) { core::writeReference(r.reference, pathOf(path)); },
           py::arg("path"))
      .def("__len__", [](const PyReference& r) { return r.reference.size(); });

  m.def(
      "load_reference",
      [](const py::object& path) {
        PyReference r;
        r.reference = core::readReference(pathOf(path));
        return r;
      },
      py::arg("path"), "Reads a REF.csv; raises tubewalk.InputError.");

  m.def(
      "plan",
      [](const py::object& mission, const py::object& design) {
        const std::string path = pathOf(mission);
        const auto d = designArg(design);
        LongCall call;
        PyReference out;
        const planning::PlanResult r = call.run([&] {
          std::lock_guard<std::mutex> lock(planningMutex());
          const planning::Mission ms = planning::loadMission(path);
          return planning::planMission(ms, d ? &d->artifact : nullptr);
        });
        if (r.status != planning::PlanStatus::kOk) {
          py::object e = py::handle(plan_error.ptr())(planning::toString(r.status) + ": " + r.message);
          e.attr("status") = planning::toString(r.status);
          e.attr("message") = r.message;
          PyErr_SetObject(plan_error.ptr(), e.ptr());
          throw py::error_already_set();
        }
        out.reference = r.reference;
        out.status = planning::toString(r.status);
        out.message = r.message;
        out.warnings = r.warnings;
        out.certified = r.certified;
        out.plan_seconds = r.plan_seconds;
        out.refine_seconds = r.refine_seconds;
        out.max_dynamics_residual = r.check.max_dynamics_residual;
        return out;
      },
      py::arg("mission"), py::arg("design") = py::none(),
      "The plan of `tubewalk plan MISSION [--design D]`: OMPL (if the mission asks) and Ipopt multiple shooting. "
      "Returns a Reference; raises tubewalk.PlanError when no reference is found, tubewalk.InputError on bad input. "
      "Planning calls are serialised (Ipopt is not thread-safe); the GIL is released.");

  m.def(
      "simulate",
      [](const py::object& problem, const py::object& design, const py::object& reference, const std::string& disturbance,
         std::uint64_t seed, int substeps, const std::string& coriolis, int steps, int extra_samples,
         const py::object& offset, int max_iterations, bool warm_start) {
        const auto pr = problemArg(problem);
        const auto d = designArg(design);
        if (!d) throw py::type_error("simulate needs a design");
        const core::DesignArtifact& art = d->artifact;
        if (art.model != pr->model->name())
          throw InputError("model", art.model, "the design's model must be the problem's " + pr->model->name());
        const core::Reference ref = referenceArg(reference, &art);
        runtime::SimulationOptions so;
        so.steps = steps;
        so.extra_samples = extra_samples;
        so.initial_offset = stateVector(offset, pr->model->stateNames(), "offset");
        LongCall call;
        runtime::SimulationLog log;
        std::vector<bool> angles;
        call.run([&] {
          runtime::TubeMpc mpc(runtime::Scheduler(art, ref, "reference"), mpcOptions(pr.get(), warm_start, max_iterations, -1.0));
          runtime::Plant plant = makePlant(*pr, coriolis, substeps, disturbance, seed, art.sample_time, mpc.inputLimits());
          log = runtime::simulate(mpc, plant, so);
          angles = mpc.scheduler().angleStates();
          return 0;
        });
        py::dict out = logDict(log);
        out["summary"] = summaryDict(runtime::summarize(log, angles));
        out["csv"] = runtime::toCsv(log);
        return out;
      },
      py::arg("problem"), py::arg("design"), py::arg("reference"), py::arg("disturbance") = "uniform", py::arg("seed") = 1,
      py::arg("substeps") = 10, py::arg("coriolis") = "problem", py::arg("steps") = -1, py::arg("extra_samples") = 0,
      py::arg("offset") = py::none(), py::arg("max_iterations") = -1, py::arg("warm_start") = true,
      "The closed loop of `tubewalk simulate` (same defaults and flags). Returns the log as numpy arrays (t, x, "
      "x_ref, u, u_ref, disturbance, node, status, qp_status, iterations, solve_time), 'summary' and 'csv' (the "
      "log.csv text the CLI writes).");

  py::class_<PyTubeMpc>(m, "TubeMpc", "The online tube MPC (runtime::TubeMpc) for closed loops written in Python.")
      .def(py::init([](const py::object& design, const py::object& reference, const py::object& problem, bool warm_start,
                       int max_iterations, double tolerance) {
             const auto d = designArg(design);
             if (!d) throw py::type_error("TubeMpc needs a design");
             std::shared_ptr<const graph::Problem> pr;
             if (!problem.is_none()) pr = problemArg(problem);
             return std::make_unique<PyTubeMpc>(*d, referenceArg(reference, &d->artifact), pr.get(), warm_start,
                                                max_iterations, tolerance);
           }),
           py::arg("design"), py::arg("reference"), py::arg("problem") = py::none(), py::arg("warm_start") = true,
           py::arg("max_iterations") = -1, py::arg("tolerance") = -1.0,
           "problem (optional) gives U and dX for a design without tube sets, as `tubewalk simulate` does.")
      .def("step", &PyTubeMpc::step, py::arg("k"), py::arg("x_meas"),
           "One control step at sample k for the measured state: returns (u, info) with info status, qp_status, "
           "iterations, node, saturated, objective, solve_seconds, error (dx) and x_nominal/u_nominal when usable.")
      .def("reset", &PyTubeMpc::reset, "forget the warm start")
      .def_property_readonly("length", [](const PyTubeMpc& c) { return c.mpc().scheduler().length(); })
      .def_property_readonly("horizon", [](const PyTubeMpc& c) { return c.mpc().scheduler().horizon(); })
      .def_property_readonly("untightened", [](const PyTubeMpc& c) { return c.mpc().untightened(); })
      .def("x_ref", [](const PyTubeMpc& c, long k) { return c.mpc().scheduler().xRef(k); }, py::arg("k"))
      .def("u_ref", [](const PyTubeMpc& c, long k) { return c.mpc().scheduler().uRef(k); }, py::arg("k"))
      .def("node", [](const PyTubeMpc& c, long k) { return c.mpc().scheduler().nodeId(k); }, py::arg("k"))
      .def("time", [](const PyTubeMpc& c, long k) { return c.mpc().scheduler().time(k); }, py::arg("k"))
      .def("input_limits", [](const PyTubeMpc& c) { return boxDict(c.mpc().inputLimits()); });

  py::class_<PyPlant>(m, "Plant", "The simulated plant of `tubewalk simulate`: RK4 with sub-steps, sat(u), disturbance in D.")
      .def(py::init([](const py::object& problem, const py::object& design, const std::string& disturbance,
                       std::uint64_t seed, int substeps, const std::string& coriolis) {
             const auto pr = problemArg(problem);
             const auto d = designArg(design);
             const double ts = d ? d->artifact.sample_time : pr->discretization.sample_time;
             core::Box u = pr->bounds.input_limits;
             if (d && d->artifact.sets.input_limits.dim() > 0) u = d->artifact.sets.input_limits;
             return std::make_unique<PyPlant>(makePlant(*pr, coriolis, substeps, disturbance, seed, ts, u));
           }),
           py::arg("problem"), py::arg("design") = py::none(), py::arg("disturbance") = "none", py::arg("seed") = 1,
           py::arg("substeps") = 10, py::arg("coriolis") = "problem")
      .def("step", &PyPlant::step, py::arg("x"), py::arg("u"), "returns (x_next, u_applied, disturbance)");

  m.def(
      "_mission",
      [](const std::string& mission, const std::string& out_dir, const std::string& design, bool no_sets,
         std::uint64_t seed, int extra_samples, bool plots, const py::object& progress) {
        missions::MissionCommandOptions o;
        o.mission_path = mission;
        o.out_dir = out_dir;
        o.design_path = design;
        o.no_sets = no_sets;
        o.seed = seed;
        o.extra_samples = extra_samples;
        o.plots = plots;
        LongCall call(progress);
        o.progress = call.hook();
        std::ostringstream out, err;
        const int rc = call.run([&] {
          std::lock_guard<std::mutex> lock(planningMutex());
          return missions::runMissionCommand(o, out, err);
        });
        return commandResult(rc, out, err);
      },
      py::arg("mission"), py::arg("out"), py::arg("design"), py::arg("no_sets"), py::arg("seed"),
      py::arg("extra_samples"), py::arg("plots"), py::arg("progress"));

  m.def(
      "_montecarlo",
      [](const std::string& mission, const std::string& out_dir, const std::string& design, int runs, std::uint64_t seed,
         int threads, int extra_samples, bool no_sets, bool plots, const py::object& progress) {
        missions::MonteCarloOptions o;
        o.mission_path = mission;
        o.out_dir = out_dir;
        o.design_path = design;
        o.runs = runs;
        o.seed = seed;
        o.threads = threads;
        o.extra_samples = extra_samples;
        o.no_sets = no_sets;
        o.plots = plots;
        LongCall call(progress);
        o.progress = call.hook();
        std::ostringstream out, err;
        const int rc = call.run([&] {
          std::lock_guard<std::mutex> lock(planningMutex());
          return missions::runMonteCarloCommand(o, out, err);
        });
        return commandResult(rc, out, err);
      },
      py::arg("mission"), py::arg("out"), py::arg("design"), py::arg("runs"), py::arg("seed"), py::arg("threads"),
      py::arg("extra_samples"), py::arg("no_sets"), py::arg("plots"), py::arg("progress"));

  m.def(
      "_study",
      [](const std::string& study, const std::string& out_dir, bool quick, bool no_sets, const py::object& progress) {
        LongCall call(progress);
        std::ostringstream out, err;
        std::string kind;
        const int rc = call.run([&] {
          if (missions::isHorizonStudy(study)) {
            kind = "horizon";
            std::lock_guard<std::mutex> lock(planningMutex());
            return missions::runHorizonStudy(study, out_dir, true, quick, out, err, no_sets, call.hook());
          }
          if (design::isEnvelopeStudy(study)) {  // as `tubewalk study` on a type: envelope file
            kind = "envelope";
            if (no_sets) throw InputError("no_sets", study, "applies to horizon studies (type: horizon) only");
            design::EnvelopeSpec spec = design::loadEnvelopeStudy(study);
            if (quick) design::makeEnvelopeQuick(spec);
            const design::EnvelopeResult r = design::runEnvelopeStudy(spec, [&](int done, int total, const std::string& label) {
              call.poll(std::to_string(done) + "/" + std::to_string(total) + " " + label);
            });
            for (const auto& w : design::writeEnvelopeOutputs(r, out_dir)) err << "warning: " << w << "\n";
            return 0;
          }
          kind = "feasibility";
          if (no_sets) throw InputError("no_sets", study, "applies to horizon studies (type: horizon) only");
          design::StudySpec spec = design::loadStudy(study);
          if (quick) {  // as `tubewalk study --quick` (apps/cmd_study.cpp)
            for (auto& a : spec.grid)
              if (a.values.size() > 2) a.values = {a.values.front(), a.values.back()};
            if (spec.has_bisection)
              spec.bisection.tolerance =
                  std::max(spec.bisection.tolerance, (spec.bisection.upper - spec.bisection.lower) / 4.0);
            spec.sample_check = 0;
          }
          const design::StudyResult r = design::runStudy(spec, [&](int done, int total, const std::string& label) {
            call.poll(std::to_string(done) + "/" + std::to_string(total) + " " + label);
          });
          for (const auto& w : design::writeStudyOutputs(r, out_dir)) err << "warning: " << w << "\n";
          return 0;
        });
        py::dict d = commandResult(rc, out, err);
        d["kind"] = kind;
        return d;
      },
      py::arg("study"), py::arg("out"), py::arg("quick"), py::arg("no_sets"), py::arg("progress"));
}

}  // namespace tubewalk::python
