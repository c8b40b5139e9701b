// Problems (load_problem, parse_problem, Problem, Graph) and designs (design, load_design, Design).
#include <fstream>
#include <sstream>

#include "bind.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/design/design.hpp"

namespace tubewalk::python {
namespace {

/// The partition graph of a problem (keeps the problem alive).
struct PyGraph {
  std::shared_ptr<const graph::Problem> problem;
  [[nodiscard]] const graph::PartitionGraph& g() const { return problem->graph; }
};

template <class F>
py::dict perNode(const graph::PartitionGraph& g, F&& f) {
  py::dict d;
  for (const auto& nd : g.nodes()) d[py::int_(nd.id)] = f(nd);
  return d;
}

py::list edgeList(const graph::PartitionGraph& g) {
  py::list l;
  for (const auto& [a, b] : g.edges()) l.append(py::make_tuple(a, b));
  return l;
}

/// JSON-compatible lists (no numpy) for to_dict().
py::list listOf(const VectorXd& v) {
  py::list l;
  for (Index i = 0; i < v.size(); ++i) l.append(v[i]);
  return l;
}
py::list listOf(const MatrixXd& M) {
  py::list l;
  for (Index i = 0; i < M.rows(); ++i) l.append(listOf(VectorXd(M.row(i).transpose())));
  return l;
}
py::dict boxList(const core::Box& b) {
  py::dict d;
  d["lower"] = listOf(b.lower);
  d["upper"] = listOf(b.upper);
  return d;
}

py::dict graphDict(const graph::PartitionGraph& g) {
  py::dict out;
  py::list nodes;
  for (const auto& nd : g.nodes()) {
    py::dict n;
    n["id"] = nd.id;
    n["cell_index"] = nd.cell_index;
    n["cell"] = boxList(nd.cell);
    n["theta"] = listOf(nd.theta);
    n["x_center"] = listOf(nd.x_center);
    n["u_center"] = listOf(nd.u_center);
    n["region"] = boxList(nd.region);
    n["input_region"] = boxList(nd.input_region);
    n["L"] = listOf(nd.L);
    n["R"] = listOf(nd.R);
    n["successors"] = g.successors(nd.id);
    nodes.append(n);
  }
  out["nodes"] = nodes;
  py::list edges;
  for (const auto& [a, b] : g.edges()) edges.append(py::make_tuple(a, b));
  out["edges"] = edges;
  py::list coords;
  for (const auto& c : g.coordinates()) {
    py::dict cd;
    cd["state"] = c.state;
    cd["wrap"] = c.wrap;
    cd["boundaries"] = c.boundaries;
    cd["centers"] = c.centers;
    coords.append(cd);
  }
  out["coordinates"] = coords;
  return out;
}

py::dict problemDict(const graph::Problem& p) {
  py::dict d;
  d["file"] = p.file;
  d["hash"] = p.hash;
  d["name"] = p.name;
  d["model"] = p.model ? p.model->name() : std::string();
  d["parameters"] = p.model ? p.model->parameters() : std::map<std::string, double>{};
  d["state_names"] = p.model ? p.model->stateNames() : std::vector<std::string>{};
  d["input_names"] = p.model ? p.model->inputNames() : std::vector<std::string>{};
  d["sample_time"] = p.discretization.sample_time;
  d["discretization"] = core::toString(p.discretization.method);
  d["substeps"] = p.discretization.substeps;
  py::dict b;
  b["state_error"] = listOf(p.bounds.state_error);
  b["input_error"] = listOf(p.bounds.input_error);
  b["disturbance"] = boxList(p.bounds.disturbance);
  b["input_limits"] = boxList(p.bounds.input_limits);
  b["jacobian_ranges"] = boxList(p.bounds.jacobian_ranges);
  d["bounds"] = b;
  py::dict mpc;
  mpc["horizon"] = p.mpc.horizon;
  mpc["terminal"] = core::toString(p.mpc.terminal);
  mpc["tube_start"] = core::toString(p.mpc.tube_start);
  mpc["max_iterations"] = p.mpc.max_iterations;
  mpc["tolerance"] = p.mpc.tolerance;
  d["mpc"] = mpc;
  d["sets"] = p.sets.compute;
  d["graph"] = graphDict(p.graph);
  return d;
}

std::shared_ptr<PyDesign> runDesign(const std::shared_ptr<const graph::Problem>& p, bool sets,
                                    const py::object& progress, const std::optional<int>& samples) {
  LongCall call(progress);
  design::DesignRunOptions o;
  o.compute_sets = sets;
  o.sample_check = samples;
  o.log = call.hook();
  auto out = std::make_shared<PyDesign>();
  call.run([&] {
    design::DesignResult r = design::designProblem(*p, o);
    out->summary = design::summarizeDesign(r);
    if (r.sets_attempted) out->summary += "tube sets: " + r.sets_status + "\n" + r.sets_summary;
    out->warnings = r.warnings;
    out->ldi = std::move(r.ldi);
    out->artifact = std::move(r.artifact);
    return 0;
  });
  return out;
}

template <class F>
py::dict perDesignNode(const PyDesign& d, F&& f) {
  py::dict out;
  for (const auto& nd : d.artifact.nodes) out[py::int_(nd.id)] = f(nd);
  return out;
}

py::dict setsDict(const core::DesignArtifact& a) {
  const core::TubeSets& s = a.sets;
  py::dict d;
  d["computed"] = s.computed;
  d["certified"] = s.certified;
  d["message"] = s.message;
  d["rpi"] = polytope(s.rpi);
  d["state_constraints"] = polytope(s.state_constraints);
  d["tightened_state"] = polytope(s.tightened_state);
  d["input_limits"] = boxDict(s.input_limits);
  d["input_error"] = boxDict(s.input_error);
  d["input_tightening"] = s.input_tightening;
  d["tube"] = s.tube;  // "common" | "per_node" (decision 131)
  py::dict terminal, dist, tight, tubes, node_tight;
  for (const auto& nd : a.nodes) {
    terminal[py::int_(nd.id)] = polytope(nd.terminal_set);
    dist[py::int_(nd.id)] = boxDict(nd.disturbance);
    tight[py::int_(nd.id)] = nd.input_tightening;
    if (s.tube == "per_node" && nd.tube_offsets.size() == s.rpi.rows()) {
      tubes[py::int_(nd.id)] = polytope(core::HPolytope(s.rpi.H, nd.tube_offsets));
      node_tight[py::int_(nd.id)] = polytope(nd.tightened_state);
    }
  }
  d["terminal"] = terminal;
  d["disturbance"] = dist;
  d["node_input_tightening"] = tight;
  d["node_tube"] = tubes;                   // per_node: Z_i per node id (empty with a common tube)
  d["node_tightened_state"] = node_tight;   // per_node: ΔX₋,i per node id
  return d;
}

}  // namespace

std::shared_ptr<const graph::Problem> problemArg(const py::object& o) {
  if (py::isinstance<PyProblem>(o)) return o.cast<const PyProblem&>().problem;
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(o));
    return std::make_shared<const graph::Problem>(graph::loadProblem(path));
  }
  throw py::type_error("expected a tubewalk.Problem or a path to a problem file");
}

std::shared_ptr<const PyDesign> designArg(const py::object& o) {
  if (o.is_none()) return nullptr;
  if (py::isinstance<PyDesign>(o)) return o.cast<std::shared_ptr<PyDesign>>();
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(o));
    auto d = std::make_shared<PyDesign>();
    d->artifact = core::readDesignArtifact(path);
    return d;
  }
  throw py::type_error("expected a tubewalk.Design, a path to a DESIGN.json or None");
}

void bindProblemDesign(py::module_& m) {
  py::class_<PyGraph>(m, "Graph", "The partition graph of a problem: node ids, directed edges (a networkx-style edge "
                                  "list, self-loops included), cells, regions and weights per node.")
      .def_property_readonly("nodes", [](const PyGraph& g) {
        std::vector<int> ids;
        for (const auto& nd : g.g().nodes()) ids.push_back(nd.id);
        return ids;
      }, "node ids (cell indices), in the problem's order")
      .def_property_readonly("edges", [](const PyGraph& g) { return edgeList(g.g()); },
                             "directed edges [(i, j), ...], sorted; networkx.DiGraph(graph.edges)")
      .def_property_readonly("cells", [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return box(n.cell); }); },
                             "{id: (d, 2) array [lower, upper] per scheduling coordinate}")
      .def_property_readonly("regions", [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return box(n.region); }); },
                             "{id: (n, 2) array}: the state box over which the node's Jacobians are bounded")
      .def_property_readonly("input_regions",
                             [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return box(n.input_region); }); })
      .def_property_readonly("theta", [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return n.theta; }); })
      .def_property_readonly("x_center", [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return n.x_center; }); })
      .def_property_readonly("u_center", [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return n.u_center; }); })
      .def_property_readonly("L", [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return n.L; }); })
      .def_property_readonly("R", [](const PyGraph& g) { return perNode(g.g(), [](const graph::Node& n) { return n.R; }); })
      .def_property_readonly("scheduling_states", [](const PyGraph& g) { return g.g().schedulingStates(); })
      .def("successors", [](const PyGraph& g, int id) { return g.g().successors(id); }, py::arg("id"))
      .def("to_dict", [](const PyGraph& g) { return graphDict(g.g()); }, "plain lists (JSON-serialisable)")
      .def("to_dot", [](const PyGraph& g) { return g.g().toDot(); })
      .def("__len__", [](const PyGraph& g) { return g.g().size(); });

  py::class_<PyProblem>(m, "Problem", "A loaded and validated problem file (docs/problem-format.md).")
      .def_property_readonly("file", [](const PyProblem& p) { return p.problem->file; })
      .def_property_readonly("hash", [](const PyProblem& p) { return p.problem->hash; })
      .def_property_readonly("name", [](const PyProblem& p) { return p.problem->name; })
      .def_property_readonly("model", [](const PyProblem& p) { return p.problem->model->name(); })
      .def_property_readonly("state_names", [](const PyProblem& p) { return p.problem->model->stateNames(); })
      .def_property_readonly("input_names", [](const PyProblem& p) { return p.problem->model->inputNames(); })
      .def_property_readonly("sample_time", [](const PyProblem& p) { return p.problem->discretization.sample_time; })
      .def_property_readonly("graph", [](const PyProblem& p) { return PyGraph{p.problem}; })
      .def("to_dict", [](const PyProblem& p) { return problemDict(*p.problem); },
           "everything loaded, as plain lists and dicts (JSON-serialisable; infinite bounds as inf)")
      .def("__repr__", [](const PyProblem& p) {
        return "<tubewalk.Problem " + p.problem->file + ": " + std::to_string(p.problem->graph.size()) + " nodes, " +
               std::to_string(p.problem->graph.edgeCount()) + " edges>";
      });

  m.def(
      "load_problem", [](const py::object& path) { return PyProblem{problemArg(path)}; }, py::arg("path"),
      "Loads and validates a problem file; raises tubewalk.InputError.");
  m.def(
      "parse_problem",
      [](const std::string& text, const std::string& source) {
        return PyProblem{std::make_shared<const graph::Problem>(graph::parseProblem(text, source))};
      },
      py::arg("text"), py::arg("source") = "<string>",
      "A problem from YAML text; `source` names it in error messages (and resolves nothing: the problem file is "
      "self-contained).");

  py::class_<PyDesign, std::shared_ptr<PyDesign>>(
      m, "Design", "A design (DESIGN.json, docs/design-format.md): per node K, P, A, B, L, R, margins; tube sets.")
      .def_property_readonly("feasible", [](const PyDesign& d) { return d.artifact.feasible; },
                             "the LMI certificate holds (see to_dict() for everything the artifact reports)")
      .def_property_readonly("nodes", [](const PyDesign& d) {
        std::vector<int> ids;
        for (const auto& nd : d.artifact.nodes) ids.push_back(nd.id);
        return ids;
      })
      .def_property_readonly("state_names", [](const PyDesign& d) { return d.artifact.state_names; })
      .def_property_readonly("input_names", [](const PyDesign& d) { return d.artifact.input_names; })
      .def_property_readonly("sample_time", [](const PyDesign& d) { return d.artifact.sample_time; })
      .def_property_readonly("problem_hash", [](const PyDesign& d) { return d.artifact.problem_hash; })
      .def_property_readonly("K", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.K; }); },
                             "{id: (m, n) gain}, u = u_ref - K dx")
      .def_property_readonly("P", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.P; }); })
      .def_property_readonly("A", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.A; }); },
                             "{id: nominal Jacobian df/dx of the discrete map at the centre}")
      .def_property_readonly("B", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.B; }); })
      .def_property_readonly("L", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.L; }); })
      .def_property_readonly("R", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.R; }); })
      .def_property_readonly("theta", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.theta; }); })
      .def_property_readonly("cells", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return box(n.cell); }); })
      .def_property_readonly("margins", [](const PyDesign& d) { return perDesignNode(d, [](const core::NodeDesign& n) { return n.margin; }); },
                             "{id: worst certificate margin of the node}")
      .def_property_readonly(
          "vertices",
          [](const PyDesign& d) {
            py::dict out;
            for (const auto& l : d.ldi) {
              const auto v = static_cast<py::ssize_t>(l.vertices.size());
              const auto n = static_cast<py::ssize_t>(l.A_nominal.rows());
              const auto mi = static_cast<py::ssize_t>(l.B_nominal.cols());
              py::array_t<double> A({v, n, n}), B({v, n, mi});
              auto a = A.mutable_unchecked<3>();
              auto b = B.mutable_unchecked<3>();
              for (py::ssize_t k = 0; k < v; ++k) {
                const auto& vx = l.vertices[static_cast<std::size_t>(k)];
                for (py::ssize_t i = 0; i < n; ++i) {
                  for (py::ssize_t j = 0; j < n; ++j) a(k, i, j) = vx.A(i, j);
                  for (py::ssize_t j = 0; j < mi; ++j) b(k, i, j) = vx.B(i, j);
                }
              }
              out[py::int_(l.id)] = py::make_tuple(A, B);
            }
            return out;
          },
          "{id: (A, B)} with A (v, n, n), B (v, n, m): the Jacobian polytope vertices (designs made in this "
          "process; empty for a loaded DESIGN.json)")
      .def_property_readonly("sets", [](const PyDesign& d) { return setsDict(d.artifact); },
                             "tube sets: rpi (Z_x), state_constraints (dX), tightened_state, terminal {id: X_f} as "
                             "{'H', 'h'} arrays; input_limits, input_error, disturbance {id} boxes; flags and message; "
                             "tube ('common' | 'per_node'), and with per-node tubes node_tube {id: Z_i} and "
                             "node_tightened_state {id: dX-_i} (rpi is then their envelope)")
      .def_property_readonly("certificate", [](const PyDesign& d) {
                               const py::object j = jsonLoads(core::toJson(d.artifact));
                               return py::object(j["certificate"]);
                             },
                             "the artifact's certificate section as a dict")
      .def_property_readonly("summary", [](const PyDesign& d) { return d.summary; },
                             "the design table of `tubewalk design` (empty for a loaded design)")
      .def_property_readonly("warnings", [](const PyDesign& d) { return d.warnings; })
      .def("to_dict", [](const PyDesign& d) { return jsonLoads(core::toJson(d.artifact)); },
           "the artifact's JSON (DESIGN.json) as a dict: every field the artifact has")
      .def("to_json", [](const PyDesign& d) { return core::toJson(d.artifact); })
      .def("save", [](const PyDesign& d, const py::object& path) {
             core::writeDesignArtifact(d.artifact, py::str(py::module_::import("os").attr("fspath")(path)));
           }, py::arg("path"), "writes DESIGN.json")
      .def("__repr__", [](const PyDesign& d) {
        return "<tubewalk.Design " + std::to_string(d.artifact.nodes.size()) + " nodes, feasible " +
               (d.artifact.feasible ? "yes" : "no") + ", sets " + (d.artifact.sets.computed ? "computed" : "none") + ">";
      });

  m.def(
      "design",
      [](const py::object& problem, bool sets, const py::object& progress, std::optional<int> samples) {
        return runDesign(problemArg(problem), sets, progress, samples);
      },
      py::arg("problem"), py::arg("sets") = true, py::arg("progress") = py::none(), py::arg("samples") = py::none(),
      "The design of `tubewalk design`: Jacobian polytopes, LMI (9), certificate and (sets=True) the tube sets. "
      "progress(line) receives the design's progress lines; the GIL is released, Ctrl-C interrupts at the next "
      "progress line. samples overrides design.sample_check. An infeasible design is a result (feasible False).");
  m.def(
      "load_design", [](const py::object& path) { return std::const_pointer_cast<PyDesign>(designArg(path)); },
      py::arg("path"), "Reads a DESIGN.json; raises tubewalk.InputError.");
}

}  // namespace tubewalk::python
