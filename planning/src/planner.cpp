// The planning pipeline: certified cells, OMPL path, Ipopt refinement, reference and walk.
#include "tubewalk/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::planning {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kStateTol = 1e-7;
constexpr double kInputTol = 1e-9;
constexpr double kClearanceTol = 1e-7;
constexpr double kResidualTol = 1e-6;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string range(double lo, double hi) { return "[" + num(lo) + ", " + num(hi) + "]"; }

/// 1-based line of `keys` (a path of mapping keys) in the YAML file, 0 when it cannot be found.
/// Only for messages: the problem was already loaded and validated from this file.
int yamlLine(const std::string& file, const std::vector<std::string>& keys) {
  try {
    YAML::Node node = YAML::LoadFile(file);
    for (const auto& k : keys) {
      if (!node.IsMap() || !node[k]) return 0;
      node = node[k];
    }
    return node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  } catch (const YAML::Exception&) {
    return 0;
  }
}

/// Mission input bounds ∩ referenceInputBox of every certified node. Throws InputError naming
/// bounds.input_error of the problem when the intersection is empty.
core::Box referenceInputBounds(const Mission& m, const std::vector<int>& certified, const core::Box& base,
                               const std::string& base_field) {
  core::Box b = base;
  const auto inames = m.problem.model->inputNames();
  for (int id : certified) {
    if (!m.problem.graph.hasNode(id)) continue;
    const core::Box nb = referenceInputBox(m.problem, id);
    if (nb.dim() != b.dim()) continue;
    b.lower = b.lower.cwiseMax(nb.lower);
    b.upper = b.upper.cwiseMin(nb.upper);
    for (Index j = 0; j < b.dim(); ++j)
      if (!(b.lower[j] < b.upper[j])) {
        const std::string& name = inames[static_cast<std::size_t>(j)];
        throw InputError("bounds.input_error." + name, num(m.problem.bounds.input_error[j]),
                         "u_center ± input_error of node " + std::to_string(id) + " " + range(nb.lower[j], nb.upper[j]) +
                             " leaves no room inside the " + base_field + " of " + name +
                             " (a reference input must lie in both: the tube design assumes it)",
                         m.problem.file, yamlLine(m.problem.file, {"bounds", "input_error", name}));
      }
  }
  return b;
}

KinoProblem kinoProblem(const Mission& m, const std::vector<int>& certified, const core::Box& sb) {
  KinoProblem kp;
  kp.model = m.problem.model;
  kp.sample_time = m.problem.discretization.sample_time;
  kp.substeps = m.substeps;
  kp.x_start = m.start;
  kp.x_goal = m.goal;
  kp.goal_tolerance = m.goal_tolerance;
  kp.u_goal = m.goal_input;
  kp.state_bounds = sb;
  if (m.sampling_bounds.dim() == m.start.size()) {
    core::Box b = m.sampling_bounds;
    for (Index i = 0; i < b.dim(); ++i) {
      if (!std::isfinite(b.lower[i])) b.lower[i] = std::isfinite(sb.lower[i]) ? sb.lower[i] : std::min(m.start[i], m.goal[i]) - 1.0;
      if (!std::isfinite(b.upper[i])) b.upper[i] = std::isfinite(sb.upper[i]) ? sb.upper[i] : std::max(m.start[i], m.goal[i]) + 1.0;
    }
    kp.sampling_bounds = b;
  }
  kp.input_bounds =
      m.use_planner ? referenceInputBounds(m, certified, m.planner_inputs, "planner.input_bounds") : m.planner_inputs;
  kp.position_x = m.position_x;
  kp.position_z = m.position_z;
  kp.obstacles = m.obstacles;
  kp.obstacle_margin = m.obstacle_margin;
  const std::set<int> ids(certified.begin(), certified.end());
  const graph::PartitionGraph* g = &m.problem.graph;
  kp.certified = [g, ids](const VectorXd& x) { return ids.count(g->cellOf(x)) > 0; };
  return kp;
}

OcpProblem ocpProblem(const Mission& m, const std::vector<int>& certified, const core::Box& sb) {
  OcpProblem op;
  op.model = m.problem.model;
  op.sample_time = m.problem.discretization.sample_time;
  op.substeps = m.substeps;
  op.x_start = m.start;
  op.x_goal = m.goal;
  op.goal_free = m.goal_free;
  op.u_goal = m.goal_input;
  op.state_bounds = sb;
  op.input_bounds = referenceInputBounds(m, certified, m.input_bounds, "mission input_bounds");
  op.position_x = m.position_x;
  op.position_z = m.position_z;
  op.obstacles = m.obstacles;
  op.obstacle_margin = m.obstacle_margin;
  op.waypoints = m.waypoints;
  op.state_weight = m.state_weight;
  op.input_weight = m.input_weight;
  op.time_weight = m.time_weight;
  op.min_duration = m.min_duration;
  op.max_duration = m.max_duration;
  return op;
}

/// Bounds of the optimiser's last iterate that hold it (issue 16): every state and input bound the
/// iterate touches (within 0.1 % of the bound's scale) on some sample, named, with the value, the
/// share of samples and the option that moves it; the free final time at its maximum too. Ipopt
/// keeps variable bounds satisfied, so an infeasible problem shows as bounds it presses against
/// while the dynamics or the goal stay unmet.
std::string activeBounds(const Mission& m, const std::vector<int>& certified, const OcpProblem& op, const Trajectory& tr) {
  if (tr.x.empty()) return {};
  const auto snames = m.problem.model->stateNames();
  const auto inames = m.problem.model->inputNames();
  const graph::Bounds& pb = m.problem.bounds;
  struct Hit {
    double share;
    std::string text;
  };
  std::vector<Hit> hits;
  const auto scan = [&](const std::vector<VectorXd>& v, const core::Box& b, Index j, bool upper, std::size_t count,
                        int& touching, int& first) {
    const double bound = upper ? b.upper[j] : b.lower[j];
    const double scale = std::max({1e-9, std::isfinite(b.upper[j] - b.lower[j]) ? b.upper[j] - b.lower[j] : 0.0, std::abs(bound)});
    touching = 0, first = -1;
    for (std::size_t k = 0; k < count && k < v.size(); ++k) {
      const double d = upper ? bound - v[k][j] : v[k][j] - bound;
      if (d <= 1e-3 * scale) {
        ++touching;
        if (first < 0) first = static_cast<int>(k);
      }
    }
  };
  const std::size_t N = tr.x.size();
  std::string cells;
  for (int c : certified) cells += (cells.empty() ? "" : ", ") + std::to_string(c);
  for (Index j = 0; j < op.state_bounds.dim(); ++j)
    for (bool upper : {false, true}) {
      const double bound = upper ? op.state_bounds.upper[j] : op.state_bounds.lower[j];
      if (!std::isfinite(bound)) continue;
      int touching = 0, first = -1;
      scan(tr.x, op.state_bounds, j, upper, N, touching, first);
      // The start and the goal are fixed: a bound touched only there is not what holds the iterate.
      if (touching == 0 || (touching == 1 && (first == 0 || first == static_cast<int>(N) - 1))) continue;
      const std::string& name = snames[static_cast<std::size_t>(j)];
      const double mb = upper ? m.state_bounds.upper[j] : m.state_bounds.lower[j];
      std::string how;
      if (bound == mb) {
        how = j == m.position_z && !upper && bound == m.floor ? "mission floor" : "mission state_bounds." + name;
      } else if (pb.jacobian_ranges.dim() == op.state_bounds.dim() && pb.state_error.size() == op.state_bounds.dim() &&
                 bound == (upper ? pb.jacobian_ranges.upper[j] - std::abs(pb.state_error[j])
                                 : pb.jacobian_ranges.lower[j] + std::abs(pb.state_error[j]))) {
        how = "problem bounds.jacobian_ranges." + name + " (minus bounds.state_error." + name + ")";
      } else {
        how = "the certified cells {" + cells + "} (more cells, or a design that certifies more nodes)";
      }
      hits.push_back({static_cast<double>(touching) / static_cast<double>(N),
                      "state " + name + " at its " + (upper ? "upper" : "lower") + " bound " + num(bound) + " on " +
                          std::to_string(touching) + "/" + std::to_string(N) + " samples from t = " +
                          num(first * tr.step) + " s (moved by " + how + ")"});
    }
  const std::size_t Nu = tr.u.size() > 1 ? tr.u.size() - 1 : tr.u.size();  // u.back(): the end's steady input
  for (Index j = 0; j < op.input_bounds.dim(); ++j)
    for (bool upper : {false, true}) {
      const double bound = upper ? op.input_bounds.upper[j] : op.input_bounds.lower[j];
      if (!std::isfinite(bound)) continue;
      int touching = 0, first = -1;
      scan(tr.u, op.input_bounds, j, upper, Nu, touching, first);
      if (touching == 0) continue;
      const std::string& name = inames[static_cast<std::size_t>(j)];
      const double mb = upper ? m.input_bounds.upper[j] : m.input_bounds.lower[j];
      const std::string how = bound == mb ? "mission input_bounds." + name + " (default: the problem's bounds.input_limits." + name + ")"
                                          : "problem bounds.input_error." + name + " around the certified nodes' u_center";
      hits.push_back({static_cast<double>(touching) / static_cast<double>(std::max<std::size_t>(Nu, 1)),
                      "input " + name + " at its " + (upper ? "upper" : "lower") + " bound " + num(bound) + " on " +
                          std::to_string(touching) + "/" + std::to_string(Nu) + " samples from t = " +
                          num(first * tr.step) + " s (moved by " + how + ")"});
    }
  std::stable_sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.share > b.share; });
  std::string s;
  const std::size_t shown = std::min<std::size_t>(hits.size(), 5);
  for (std::size_t i = 0; i < shown; ++i) s += (s.empty() ? "" : "; ") + hits[i].text;
  if (hits.size() > shown) s += "; and " + std::to_string(hits.size() - shown) + " more";
  const double T = tr.duration();
  if (T >= op.max_duration - std::max(op.sample_time, 1e-6 * op.max_duration))
    s += (s.empty() ? "" : "; ") + std::string("final time ") + num(T) + " s at its maximum (moved by mission duration.max = " +
         num(op.max_duration) + " s)";
  return s.empty() ? s : "bounds holding the last iterate: " + s;
}

/// The pipeline from m.start (optionally with a fixed first input).
PlanResult planSteps(const Mission& m, const std::vector<int>& certified, const std::optional<VectorXd>& u_start,
                     bool tube_sets, const Trajectory* warm_in = nullptr) {
  PlanResult res;
  res.certified = certified;
  if (certified.empty()) {
    res.status = PlanStatus::kInvalidStart;
    res.message = "no certified cells: the design certifies no node";
    return res;
  }
  const core::Box sb = referenceStateBounds(m, certified, tube_sets, &res.warnings);
  {
    // Validity against the mission's own bounds, so that a scheduling coordinate outside the
    // certified cells is reported as such (sb already clips it to the cells).
    const KinoProblem check = kinoProblem(m, certified, m.state_bounds);
    std::string cells;
    for (int c : certified) cells += (cells.empty() ? "" : ", ") + std::to_string(c);
    auto describe = [&](const VectorXd& x) {
      std::string why = invalidReason(check, x);
      if (why.find("certified") != std::string::npos)
        why += " (in cell " + std::to_string(m.problem.graph.cellOf(x)) + "; certified: {" + cells + "})";
      return why;
    };
    if (const auto why = describe(m.start); !why.empty()) {
      res.status = PlanStatus::kInvalidStart;
      res.message = "start is not valid: " + why;
      return res;
    }
    if (const auto why = describe(m.goal); !why.empty()) {
      res.status = PlanStatus::kInvalidGoal;
      res.message = "goal is not valid: " + why;
      return res;
    }
  }
  const KinoProblem kp = kinoProblem(m, certified, sb);
  const Trajectory* warm = warm_in;
  std::string cells_text;
  for (int c : certified) cells_text += (cells_text.empty() ? "" : " ") + std::to_string(c);
  if (m.use_planner && warm == nullptr) {
    core::reportProgress("plan: OMPL kinodynamic planner on cells {" + cells_text + "}");
    res.kino = planKinodynamic(kp, m.planner);
    res.plan_seconds = res.kino->seconds;
    core::reportProgress("plan: OMPL " + res.kino->message + " (" + std::to_string(res.kino->iterations) +
                         " iterations, " + core::shortNumber(res.kino->seconds) + " s)");
    if (res.kino->status == KinoStatus::kInvalidStart || res.kino->status == KinoStatus::kInvalidGoal) {
      res.status = res.kino->status == KinoStatus::kInvalidStart ? PlanStatus::kInvalidStart : PlanStatus::kInvalidGoal;
      res.message = res.kino->message;
      return res;
    }
    if (res.kino->status == KinoStatus::kTimeout) {
      res.status = PlanStatus::kNoPath;
      res.message = "goal unreachable within the planner budget: " + res.kino->message;
      return res;
    }
    warm = &res.kino->path;
  }
  OcpProblem op = ocpProblem(m, certified, sb);
  op.u_start = u_start;
  core::reportProgress(std::string("plan: Ipopt multiple shooting") + (warm ? " from the OMPL path" : ""));
  res.ocp = optimizeTrajectory(op, m.optimizer, warm);
  res.refine_seconds = res.ocp.seconds;
  core::reportProgress("plan: Ipopt " + res.ocp.message + " (" + std::to_string(res.ocp.iterations) + " iterations, " +
                       core::shortNumber(res.ocp.seconds) + " s)");
  if (!isUsable(res.ocp.status)) {
    if (res.kino && res.kino->status == KinoStatus::kApproximate) {
      res.status = PlanStatus::kNoPath;
      res.message = "goal unreachable within the budget: the planner found only an approximate path (" +
                    res.kino->message + ") and its refinement failed (" + res.ocp.message + ")";
      if (const std::string b = activeBounds(m, certified, op, res.ocp.trajectory); !b.empty()) res.message += "; " + b;
    } else {
      res.status = PlanStatus::kOptimizerFailed;
      res.message = "trajectory optimisation failed: " + res.ocp.message;
      if (res.kino) res.message += " (planner: " + res.kino->message + ")";
      if (const std::string b = activeBounds(m, certified, op, res.ocp.trajectory); !b.empty()) res.message += "; " + b;
    }
    return res;
  }
  const auto& tr = res.ocp.trajectory;
  core::Reference& r = res.reference;
  r.state_names = m.problem.model->stateNames();
  r.input_names = m.problem.model->inputNames();
  for (int k = 0; k <= tr.intervals(); ++k) {
    r.t.push_back(k * tr.step);
    r.x.push_back(tr.x[static_cast<std::size_t>(k)]);
    r.u.push_back(tr.u[static_cast<std::size_t>(k)]);
    r.node.push_back(m.problem.graph.cellOf(tr.x[static_cast<std::size_t>(k)]));
  }
  res.status = PlanStatus::kOk;
  res.message = res.ocp.message;
  if (res.kino) res.message = res.kino->message + "; " + res.message;
  return res;
}

/// planSteps, with the consistency warnings appended to the message (success or not).
PlanResult planFrom(const Mission& m, const std::vector<int>& certified, const std::optional<VectorXd>& u_start,
                    bool tube_sets, const Trajectory* warm = nullptr) {
  PlanResult res = planSteps(m, certified, u_start, tube_sets, warm);
  for (const auto& w : res.warnings) res.message += (res.message.empty() ? "warning: " : "; warning: ") + w;
  return res;
}

bool hasTubeSets(const core::DesignArtifact* design) { return design != nullptr && design->sets.computed; }

}  // namespace

std::string toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kInvalidStart:
      return "invalid_start";
    case PlanStatus::kInvalidGoal:
      return "invalid_goal";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kOptimizerFailed:
      return "optimizer_failed";
    case PlanStatus::kReferenceRefused:
      return "reference_refused";
  }
  return "optimizer_failed";
}

std::vector<int> certifiedCells(const Mission& m, const core::DesignArtifact* design) {
  std::vector<int> ids;
  if (design != nullptr) {
    if (!design->problem_hash.empty() && !m.problem.hash.empty() && design->problem_hash != m.problem.hash)
      throw InputError("problem_hash", design->problem_hash,
                       "the design was made for another problem (" + design->problem_file + ") than the mission's " +
                           m.problem_file + " (hash " + m.problem.hash + ")");
    const std::set<int> bad(design->infeasible_nodes.begin(), design->infeasible_nodes.end());
    for (const auto& nd : design->nodes) {
      const bool ok = design->feasible || (nd.K.size() > 0 && !bad.count(nd.id));
      if (!ok) continue;
      if (!m.problem.graph.hasNode(nd.id))
        throw InputError("nodes.id", std::to_string(nd.id), "is not a node of the mission's problem graph");
      ids.push_back(nd.id);
    }
    return ids;
  }
  if (!m.cells.empty()) return m.cells;
  return m.problem.graph.ids();
}

core::Box referenceStateBounds(const Mission& m, const std::vector<int>& certified, bool tube_sets,
                               std::vector<std::string>* warnings) {
  core::Box b = m.state_bounds;
  // The tracking error may add ΔX to the reference: keep x_ref inside jacobian_ranges ⊖ ΔX, where
  // the node polytopes (and the tube's disturbance bound) hold.
  const graph::Bounds& pb = m.problem.bounds;
  if (pb.jacobian_ranges.dim() == b.dim() && pb.state_error.size() == b.dim()) {
    const auto names = m.problem.model->stateNames();
    for (Index j = 0; j < b.dim(); ++j) {
      const double rlo = pb.jacobian_ranges.lower[j], rhi = pb.jacobian_ranges.upper[j];
      if (!std::isfinite(rlo) || !std::isfinite(rhi)) continue;
      const double e = std::abs(pb.state_error[j]);
      const double lo = rlo + e, hi = rhi - e;
      // Rounding: ±0.1 ⊖ 0.1 is exactly {0}; a width within 1e-12 of the range counts as a point.
      const double tol = 1e-12 * std::max({1.0, std::abs(rlo), std::abs(rhi)});
      if (hi - lo > tol) {
        b.lower[j] = std::max(b.lower[j], lo);
        b.upper[j] = std::min(b.upper[j], hi);
        continue;
      }
      const std::string& name = names[static_cast<std::size_t>(j)];
      const bool point = hi - lo >= -tol;
      const double mid = 0.5 * (rlo + rhi);
      const std::string what = "jacobian_ranges minus state_error (" + num(e) + ") is " +
                               (point ? "the single point " + num(mid) : std::string("empty")) +
                               ": a reference that moves in " + name + " puts x_ref + Δx outside the range where the "
                               "node polytopes (LMI (9)) hold";
      const int line = yamlLine(m.problem.file, {"bounds", "jacobian_ranges", name});
      const InputError msg("bounds.jacobian_ranges." + name, range(rlo, rhi),
                           what + (tube_sets ? (point ? "; with tube sets the reference is held at " + num(mid) +
                                                            " (the design's reference region)"
                                                      : std::string("; the tube sets cannot cover any reference: "
                                                                    "widen the range to more than 2·state_error"))
                                             : "; not clipped (without tube sets nothing relies on it, the flight is not "
                                               "certified); widen the range to more than 2·state_error for a tube design"),
                           m.problem.file, line);
      if (tube_sets && !point) throw msg;
      if (tube_sets) {
        b.lower[j] = std::max(b.lower[j], mid);
        b.upper[j] = std::min(b.upper[j], mid);
      }
      if (warnings != nullptr) warnings->push_back(msg.what());
    }
  }
  const auto& coords = m.problem.graph.coordinates();
  if (coords.size() != 1 || certified.empty()) return b;
  const auto& c = coords.front();
  const double th0 = m.start[c.state];
  std::vector<std::pair<double, double>> iv;
  for (int id : certified) {
    const auto& cell = m.problem.graph.node(id).cell;
    double lo = cell.lower[0], up = cell.upper[0];
    if (c.wrap) {
      const double shift = kTwoPi * std::round((0.5 * (lo + up) - th0) / kTwoPi);
      lo -= shift;
      up -= shift;
    }
    iv.emplace_back(lo, up);
  }
  std::sort(iv.begin(), iv.end());
  std::vector<std::pair<double, double>> merged;
  for (const auto& p : iv) {
    if (!merged.empty() && p.first <= merged.back().second + 1e-9)
      merged.back().second = std::max(merged.back().second, p.second);
    else
      merged.push_back(p);
  }
  for (const auto& p : merged) {
    if (th0 >= p.first && th0 < p.second) {
      if (c.wrap && p.second - p.first >= kTwoPi - 1e-9) break;  // the whole circle: no bound
      constexpr double kInset = 1e-6;
      b.lower[c.state] = std::max(b.lower[c.state], p.first + kInset);
      b.upper[c.state] = std::min(b.upper[c.state], p.second - kInset);
      break;
    }
  }
  return b;
}

ReferenceCheck checkReference(const Mission& m, const std::vector<int>& certified, const core::Reference& r) {
  ReferenceCheck ck;
  auto fail = [&ck](int k, const std::string& msg) {
    if (ck.ok) {
      ck.ok = false;
      ck.sample = k;
      ck.message = "sample " + std::to_string(k) + ": " + msg;
    }
  };
  const auto& model = *m.problem.model;
  const double ts = m.problem.discretization.sample_time;
  const core::DiscreteModel f(m.problem.model, core::Discretization{core::DiscretizationMethod::kRk4, m.substeps, ts});
  const std::set<int> ids(certified.begin(), certified.end());
  const auto names = model.stateNames();
  std::vector<int> walk;
  for (int k = 0; k < r.size(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const VectorXd& x = r.x[ku];
    const VectorXd& u = r.u[ku];
    if (k + 1 < r.size()) {
      if (std::abs(r.t[ku + 1] - r.t[ku] - ts) > 1e-9) fail(k + 1, "time step " + num(r.t[ku + 1] - r.t[ku]) + " != T_s");
      const double res = (f.step(x, u) - r.x[ku + 1]).lpNorm<Eigen::Infinity>();
      ck.max_dynamics_residual = std::max(ck.max_dynamics_residual, res);
      if (res > kResidualTol) fail(k + 1, "dynamics residual " + num(res) + " > 1e-6");
    }
    const double uv = std::max((m.input_bounds.lower - u).maxCoeff(), (u - m.input_bounds.upper).maxCoeff());
    ck.max_input_violation = std::max(ck.max_input_violation, std::max(0.0, uv));
    if (uv > kInputTol) fail(k, "input outside the input bounds by " + num(uv));
    if (m.problem.graph.hasNode(r.node[ku])) {
      const core::Box ub = referenceInputBox(m.problem, r.node[ku]);
      if (ub.dim() == u.size()) {
        const double ev = std::max((ub.lower - u).maxCoeff(), (u - ub.upper).maxCoeff());
        ck.max_input_error_violation = std::max(ck.max_input_error_violation, std::max(0.0, ev));
      }
    }
    for (Index i = 0; i < x.size(); ++i) {
      const double v = std::max(m.state_bounds.lower[i] - x[i], x[i] - m.state_bounds.upper[i]);
      ck.max_state_violation = std::max(ck.max_state_violation, std::max(0.0, v));
      if (v > kStateTol) fail(k, names[static_cast<std::size_t>(i)] + " = " + num(x[i]) + " outside its bounds");
    }
    for (const auto& o : m.obstacles) {
      const double cl = o.distance(x[m.position_x], x[m.position_z]) - m.obstacle_margin;
      ck.min_obstacle_clearance = std::min(ck.min_obstacle_clearance, cl);
      if (cl < -kClearanceTol) fail(k, "closer than the margin to obstacle '" + o.name + "' (" + num(cl) + " m)");
    }
    const int cell = m.problem.graph.cellOf(x);
    if (!ids.count(cell)) fail(k, "scheduling coordinate in cell " + std::to_string(cell) + ", not a certified cell");
    if (r.node[ku] != cell)
      fail(k, "node column says " + std::to_string(r.node[ku]) + " but the state lies in cell " + std::to_string(cell));
    walk.push_back(cell);
  }
  if (int k = -1; ck.ok) {
    const std::string why = referenceInputErrorViolation(m.problem, r, &k);
    if (!why.empty()) {
      ck.ok = false;
      ck.sample = k;
      ck.message = why;
    }
  }
  if (ck.ok) {
    const graph::PartitionGraph g = m.problem.graph.subgraph(certified);
    const graph::WalkCheck wc = g.validateWalk(walk);
    if (!wc.ok()) fail(wc.sample, wc.message.empty() ? "walk breaks an edge" : wc.message);
  }
  return ck;
}

core::Box referenceInputBox(const graph::Problem& p, int id) {
  const graph::Node& nd = p.graph.node(id);
  const core::Box& U = p.bounds.input_limits;
  const Index mi = nd.u_center.size();
  if (mi == 0 || p.bounds.input_error.size() != mi) return U;
  const VectorXd e = p.bounds.input_error.cwiseAbs();
  core::Box b(nd.u_center - e, nd.u_center + e);
  if (U.dim() == mi) {
    b.lower = b.lower.cwiseMax(U.lower);
    b.upper = b.upper.cwiseMin(U.upper);
  }
  return b;
}

std::string referenceInputErrorViolation(const graph::Problem& p, const core::Reference& r, int* sample) {
  const auto inames = p.model->inputNames();
  for (int k = 0; k < r.size(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (ku >= r.node.size() || !p.graph.hasNode(r.node[ku])) continue;
    const core::Box b = referenceInputBox(p, r.node[ku]);
    const VectorXd& u = r.u[ku];
    if (b.dim() != u.size()) continue;
    for (Index j = 0; j < u.size(); ++j) {
      if (u[j] >= b.lower[j] - kInputTol && u[j] <= b.upper[j] + kInputTol) continue;
      if (sample != nullptr) *sample = k;
      const std::string& name = inames[static_cast<std::size_t>(j)];
      const double c = p.graph.node(r.node[ku]).u_center[j];
      return "sample " + std::to_string(k) + " (node " + std::to_string(r.node[ku]) + "): input " + name + " = " +
             num(u[j]) + ": must lie in u_center ± input_error = " + num(c) + " ± " +
             num(std::abs(p.bounds.input_error[j])) + " = " + range(b.lower[j], b.upper[j]) +
             " (bounds.input_error." + name + " of " + p.file +
             "): the tube design's sampled discretisation-error bound assumes the reference input there";
    }
  }
  return "";
}

PlanResult planMission(const Mission& m, const core::DesignArtifact* design) {
  const std::vector<int> certified = certifiedCells(m, design);
  PlanResult res = planFrom(m, certified, std::nullopt, hasTubeSets(design));
  if (res.status == PlanStatus::kOk) {
    res.check = checkReference(m, certified, res.reference);
    if (!res.check.ok) {
      res.status = PlanStatus::kReferenceRefused;
      res.message = "reference refused: " + res.check.message;
    }
  }
  return res;
}

PlanResult replan(const Mission& m, const core::DesignArtifact* design, const core::Reference& current, double t_replan,
                  double goal_x, double goal_z, const ReplanBudget& budget) {
  current.validate("current reference");
  if (current.size() < 1) throw InputError("reference", "0 samples", "needs at least one sample");
  const double ts = m.problem.discretization.sample_time;
  if (!(t_replan >= current.t.front()) || !std::isfinite(t_replan))
    throw InputError("replan_at", num(t_replan), "must be a time >= the reference start " + num(current.t.front()));
  int ks = static_cast<int>(std::ceil((t_replan - current.t.front()) / ts - 1e-9));
  ks = std::clamp(ks, 0, current.size() - 1);
  return replanAtSample(m, design, current, ks, goal_x, goal_z, budget);
}

PlanResult replanAtSample(const Mission& m, const core::DesignArtifact* design, const core::Reference& current_in,
                          int ks, double goal_x, double goal_z, const ReplanBudget& budget, const Trajectory* warm_start,
                          const std::vector<int>* certified_in) {
  current_in.validate("current reference");
  if (current_in.size() < 1) throw InputError("reference", "0 samples", "needs at least one sample");
  if (ks < 0) throw InputError("splice sample", std::to_string(ks), "must be >= 0");
  const double ts = m.problem.discretization.sample_time;
  // Beyond the end the loop holds the last sample: the flown reference, written out to k_s.
  const core::Reference* cur = &current_in;
  core::Reference held;
  if (ks >= current_in.size()) {
    held = current_in;
    while (held.size() <= ks) {
      held.t.push_back(held.t.back() + ts);
      held.x.push_back(held.x.back());
      held.u.push_back(held.u.back());
      held.node.push_back(held.node.back());
    }
    cur = &held;
  }
  const core::Reference& current = *cur;
  Mission m2 = m;
  m2.start = current.x[static_cast<std::size_t>(ks)];
  m2.waypoints.clear();  // fractions of the first plan's duration: not of a continuation
  VectorXd goal = m.goal;
  goal[m.position_x] = goal_x;
  goal[m.position_z] = goal_z;
  {
    const auto& model = *m.problem.model;
    const auto u = model.steadyStateInput(goal);
    VectorXd xdot(goal.size());
    if (u) model.rhs(goal, *u, xdot);
    if (!u || xdot.lpNorm<Eigen::Infinity>() > 1e-9)
      throw InputError("new_goal", num(goal_x) + "," + num(goal_z),
                       "is not a hover steady state (altitude is relative to the cruise altitude: z must be 0, "
                       "docs/decisions.md 4)");
    m2.goal = goal;
    m2.goal_input = *u;
  }
  m2.planner.iterations = budget.planner_iterations;
  m2.planner.seconds = budget.planner_seconds;
  m2.optimizer.max_iterations = budget.optimizer_iterations;
  m2.optimizer.max_seconds = budget.optimizer_seconds;
  m2.optimizer.wall_deadline = budget.wall_deadline;
  if (budget.block > 0) m2.optimizer.block = budget.block;
  if (budget.tolerance > 0.0) m2.optimizer.tolerance = budget.tolerance;
  if (budget.mu_init > 0.0) m2.optimizer.mu_init = budget.mu_init;
  if (budget.bound_push > 0.0) m2.optimizer.bound_push = budget.bound_push;
  if (budget.constraint_tolerance > 0.0) m2.optimizer.constraint_tolerance = std::min(budget.constraint_tolerance, 1e-6);
  m2.min_duration = std::max(budget.min_duration, ts);
  m2.max_duration = budget.max_duration > 0.0 ? budget.max_duration : m.max_duration;
  if (m2.max_duration < m2.min_duration)
    throw InputError("replan.max_duration", num(m2.max_duration), "must be >= the minimum duration " + num(m2.min_duration));
  const std::vector<int> certified = certified_in != nullptr ? *certified_in : certifiedCells(m, design);
  PlanResult res = planFrom(m2, certified, current.u[static_cast<std::size_t>(ks)], hasTubeSets(design), warm_start);
  if (res.status != PlanStatus::kOk) return res;
  core::Reference spliced;
  spliced.state_names = current.state_names;
  spliced.input_names = current.input_names;
  for (int k = 0; k < ks; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    spliced.t.push_back(current.t[ku]);
    spliced.x.push_back(current.x[ku]);
    spliced.u.push_back(current.u[ku]);
    spliced.node.push_back(current.node[ku]);
  }
  const double t0 = current.t[static_cast<std::size_t>(ks)];
  for (int k = 0; k < res.reference.size(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    spliced.t.push_back(t0 + res.reference.t[ku]);
    // The splice sample itself is the flown one, bit for bit (Ipopt holds x_0 = start to its
    // tolerance only): the loop's continuity rule compares exactly.
    spliced.x.push_back(k == 0 ? current.x[static_cast<std::size_t>(ks)] : res.reference.x[ku]);
    spliced.u.push_back(k == 0 ? current.u[static_cast<std::size_t>(ks)] : res.reference.u[ku]);
    spliced.node.push_back(k == 0 ? current.node[static_cast<std::size_t>(ks)] : res.reference.node[ku]);
  }
  res.reference = std::move(spliced);
  res.check = checkReference(m2, certified, res.reference);
  if (!res.check.ok) {
    res.status = PlanStatus::kReferenceRefused;
    res.message = "spliced reference refused: " + res.check.message;
  } else {
    res.message = "spliced at sample " + std::to_string(ks) + " (t = " + num(t0) + " s): " + res.message;
  }
  return res;
}

}  // namespace tubewalk::planning
