// Mission file loader (docs/mission-format.md). yaml-cpp stays in this file.
#include "tubewalk/planning/mission.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/expression_model.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/planning/online_planner.hpp"

namespace tubewalk::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A YAML node with its dotted path and 1-based line (a missing key keeps its parent's line).
/// Never assigned: yaml-cpp node assignment writes through to the document.
struct Field {
  YAML::Node node;
  std::string path;
  int line = 1;
  const std::string* file = nullptr;

  Field(YAML::Node n, std::string p, int parent_line, const std::string* f)
      : node(std::move(n)), path(std::move(p)), line(parent_line), file(f) {
    if (node.IsDefined()) {
      const YAML::Mark m = node.Mark();
      if (!m.is_null() && m.line >= 0) line = m.line + 1;
    }
  }
  Field& operator=(const Field&) = delete;

  [[nodiscard]] bool present() const { return node.IsDefined() && !node.IsNull(); }
  [[nodiscard]] std::string text() const {
    if (!present()) return "(missing)";
    if (node.IsScalar()) return node.Scalar();
    return node.IsMap() ? "(mapping)" : "(sequence)";
  }
  [[noreturn]] void fail(const std::string& rule) const {
    throw InputError(path.empty() ? std::string("(document)") : path, text(), rule, *file, line);
  }
  [[nodiscard]] Field operator[](const std::string& k) const {
    const YAML::Node& cn = node;  // const access never inserts
    return Field(node.IsMap() ? cn[k] : YAML::Node(YAML::NodeType::Undefined), path.empty() ? k : path + "." + k, line,
                 file);
  }
  [[nodiscard]] Field at(std::size_t i) const {
    const YAML::Node& cn = node;
    return Field(cn[i], path + "[" + std::to_string(i) + "]", line, file);
  }
  [[nodiscard]] double real() const {
    if (!present() || !node.IsScalar()) fail("must be a number");
    if (node.Tag() == "!") fail("must be a number, not a quoted string");
    double v = 0.0;
    if (auto rule = core::parseDecimal(node.Scalar(), v)) fail(*rule);
    // Same bound as the problem file (decision 76).
    if (std::abs(v) > 1e12) fail("must be within +-1e12 (values are physical quantities in SI units)");
    return v;
  }
  [[nodiscard]] double real(double def) const { return present() ? real() : def; }
  [[nodiscard]] long integer(long lo, long hi) const {
    const double v = real();
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
      fail("must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<long>(v);
  }
  [[nodiscard]] std::string str() const {
    if (!present() || !node.IsScalar()) fail("must be a string");
    return node.Scalar();
  }
  [[nodiscard]] std::vector<double> reals(std::size_t count) const {
    if (!present() || !node.IsSequence() || node.size() != count)
      fail("must be a list of " + std::to_string(count) + " numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < count; ++i) v.push_back(at(i).real());
    return v;
  }
  void requireMap() const {
    if (!present() || !node.IsMap()) fail("must be a mapping");
  }
  /// Every key must be one of `allowed`.
  void keys(const std::set<std::string>& allowed) const {
    requireMap();
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) Field(kv.first, path, line, file).fail("keys must be plain names");
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second)
        Field(kv.first, path.empty() ? k : path + "." + k, line, file).fail("duplicate key");
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Field(kv.first, path.empty() ? k : path + "." + k, line, file).fail("unknown key; allowed: " + list);
      }
    }
  }
};

int stateIndex(const Field& f, const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string list;
  for (const auto& a : names) list += (list.empty() ? "" : ", ") + a;
  throw InputError(f.path, name, "unknown name; the model has: " + list, *f.file, f.line);
}

/// Fails on a duplicate or non-scalar key of mapping `f` (yaml-cpp keeps both and `f[k]` would
/// silently return the first).
void uniqueKeys(const Field& f) {
  std::set<std::string> seen;
  for (const auto& kv : f.node) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    Field key(kv.first, f.path.empty() ? k : f.path + "." + k, f.line, f.file);
    if (!kv.first.IsScalar()) key.fail("keys must be plain names");
    if (!seen.insert(k).second) key.fail("duplicate key");
  }
}

/// {name: value} into v (by model names).
void namedValues(const Field& f, const std::vector<std::string>& names, VectorXd& v) {
  if (!f.present()) return;
  f.requireMap();
  uniqueKeys(f);
  for (const auto& kv : f.node) {
    const std::string k = kv.first.Scalar();
    const Field e = f[k];
    v[stateIndex(e, names, k)] = e.real();
  }
}

/// {name: [lo, hi]} into box b (by model names).
void namedRanges(const Field& f, const std::vector<std::string>& names, core::Box& b) {
  if (!f.present()) return;
  f.requireMap();
  uniqueKeys(f);
  for (const auto& kv : f.node) {
    const std::string k = kv.first.Scalar();
    const Field e = f[k];
    const int i = stateIndex(e, names, k);
    const auto r = e.reals(2);
    if (!(r[0] <= r[1])) e.fail("must be [lower, upper] with lower <= upper");
    b.lower[i] = r[0];
    b.upper[i] = r[1];
  }
}

Obstacle parseObstacle(const Field& f, std::size_t index) {
  f.keys({"name", "circle", "box"});
  Obstacle o;
  o.name = f["name"].present() ? f["name"].str() : "obstacle " + std::to_string(index);
  const Field c = f["circle"], b = f["box"];
  if (c.present() == b.present()) f.fail("must have exactly one of circle, box");
  if (c.present()) {
    c.keys({"center", "radius"});
    o.shape = Obstacle::Shape::kCircle;
    const auto ctr = c["center"].reals(2);
    o.cx = ctr[0];
    o.cz = ctr[1];
    o.radius = c["radius"].real();
    if (!(o.radius > 0.0)) c["radius"].fail("must be > 0");
  } else {
    b.keys({"center", "half_size"});
    o.shape = Obstacle::Shape::kBox;
    const auto ctr = b["center"].reals(2);
    const auto hs = b["half_size"].reals(2);
    o.cx = ctr[0];
    o.cz = ctr[1];
    o.hx = hs[0];
    o.hz = hs[1];
    if (!(o.hx > 0.0 && o.hz > 0.0)) b["half_size"].fail("must be two numbers > 0");
  }
  return o;
}

}  // namespace

Mission parseMission(const std::string& text, const std::string& source, const std::string& base_dir) {
  core::checkYamlText(text, source);
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError("(document)", "malformed YAML", e.msg, source, e.mark.line >= 0 ? e.mark.line + 1 : 1);
  }
  const Field root(doc, "", 1, &source);
  root.keys({"name", "problem", "workspace", "start", "goal", "goal_free", "floor", "obstacles", "obstacle_margin", "duration",
             "state_bounds", "input_bounds", "weights", "planner", "optimizer", "cells", "disturbance", "substeps", "stage_weights",
             "goal_changes", "moving_goal", "replan", "waypoints"});
  Mission m;
  m.file = source;
  m.name = root["name"].present() ? root["name"].str() : std::filesystem::path(source).stem().string();
  {
    const Field pf = root["problem"];
    std::filesystem::path pp(pf.str());
    if (pp.is_relative()) pp = std::filesystem::path(base_dir) / pp;
    m.problem_file = pp.lexically_normal().string();
    std::error_code ec;  // non-throwing: a mutated path may be too long for the file system
    if (!std::filesystem::is_regular_file(m.problem_file, ec))
      pf.fail("not found or not a regular file (resolved to " + m.problem_file + ")");
    m.problem = graph::loadProblem(m.problem_file);
  }
  const auto& model = *m.problem.model;
  const auto names = model.stateNames();
  const auto inames = model.inputNames();
  const int n = model.stateDim(), mi = model.inputDim();
  {
    // The two position-like states for goals, obstacles and plots (default: x and z, the drone's).
    const Field ws = root["workspace"];
    if (ws.present()) {
      if (!ws.node.IsSequence() || ws.node.size() != 2) ws.fail("must be a list of two state names, e.g. [x, z]");
      m.position_x = stateIndex(ws.at(0), names, ws.at(0).str());
      m.position_z = stateIndex(ws.at(1), names, ws.at(1).str());
      if (m.position_x == m.position_z) ws.fail("must name two different states");
    } else {
      const bool drone_like = std::find(names.begin(), names.end(), "x") != names.end() &&
                              std::find(names.begin(), names.end(), "z") != names.end();
      if (!drone_like) {
        std::string list;
        for (const auto& a : names) list += (list.empty() ? "" : ", ") + a;
        throw InputError("workspace", "(missing)",
                         "the model has no states x and z; name the two position-like states, e.g. workspace: [" +
                             names[0] + ", " + names[names.size() > 1 ? 1 : 0] + "] (the model has: " + list + ")",
                         source, 1);
      }
      m.position_x = stateIndex(root, names, "x");
      m.position_z = stateIndex(root, names, "z");
    }
  }

  m.start = VectorXd::Zero(n);
  namedValues(root["start"], names, m.start);
  m.goal = VectorXd::Zero(n);
  if (!root["goal"].present()) root["goal"].fail("a goal is required");
  namedValues(root["goal"], names, m.goal);
  m.goal_free.assign(static_cast<std::size_t>(n), false);
  if (root["goal_free"].present()) {
    const Field gf = root["goal_free"];
    if (!gf.node.IsSequence()) gf.fail("must be a list of state names");
    for (std::size_t i = 0; i < gf.node.size(); ++i)
      m.goal_free[static_cast<std::size_t>(stateIndex(gf.at(i), names, gf.at(i).str()))] = true;
  }
  {
    // The goal must be a steady state of its input: F(x_goal, u_goal) = 0 in the fixed states.
    const auto u = model.steadyStateInput(m.goal);
    if (!u) root["goal"].fail("must be a steady state of the model: " + core::steadyStateFailure(model, m.goal));
    m.goal_input = *u;
    VectorXd xdot(n);
    model.rhs(m.goal, m.goal_input, xdot);
    for (int i = 0; i < n; ++i)
      if (std::abs(xdot[i]) > 1e-9)
        root["goal"].fail("is not a steady state: d" + names[static_cast<std::size_t>(i)] +
                          "/dt != 0 (altitudes are relative to the cruise altitude, z = 0; docs/decisions.md 4)");
  }
  m.floor = root["floor"].real(-kInf);
  if (root["obstacles"].present()) {
    const Field ob = root["obstacles"];
    if (!ob.node.IsSequence()) ob.fail("must be a list");
    for (std::size_t i = 0; i < ob.node.size(); ++i) m.obstacles.push_back(parseObstacle(ob.at(i), i));
  }
  m.obstacle_margin = root["obstacle_margin"].real(0.0);
  if (m.obstacle_margin < 0.0) root["obstacle_margin"].fail("must be >= 0");
  {
    const Field d = root["duration"];
    d.keys({"min", "max"});
    m.min_duration = d["min"].real();
    m.max_duration = d["max"].real(m.min_duration);
    const double ts = m.problem.discretization.sample_time;
    if (!(m.min_duration >= ts)) d["min"].fail("must be >= the sample time");
    if (!(m.max_duration >= m.min_duration) || m.max_duration > 3600.0) d["max"].fail("must be in [min, 3600] s");
  }
  m.state_bounds = core::Box(VectorXd::Constant(n, -kInf), VectorXd::Constant(n, kInf));
  namedRanges(root["state_bounds"], names, m.state_bounds);
  if (std::isfinite(m.floor)) m.state_bounds.lower[m.position_z] = std::max(m.state_bounds.lower[m.position_z], m.floor);
  m.input_bounds = m.problem.bounds.input_limits;
  if (m.input_bounds.dim() != mi)
    m.input_bounds = core::Box(VectorXd::Constant(mi, -kInf), VectorXd::Constant(mi, kInf));
  namedRanges(root["input_bounds"], inames, m.input_bounds);
  if (!m.input_bounds.lower.allFinite() || !m.input_bounds.upper.allFinite())
    root["input_bounds"].fail("every input needs finite bounds (here or in the problem's bounds.input_limits)");

  m.state_weight = VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const auto& nm = names[static_cast<std::size_t>(i)];
    if (i != m.position_x && i != m.position_z && nm != "iz") m.state_weight[i] = 1.0;
  }
  m.input_weight = VectorXd::Ones(mi);
  {
    const Field w = root["weights"];
    if (w.present()) {
      w.keys({"state", "input", "time"});
      namedValues(w["state"], names, m.state_weight);
      namedValues(w["input"], inames, m.input_weight);
      m.time_weight = w["time"].real(m.time_weight);
      if ((m.state_weight.array() < 0).any()) w["state"].fail("weights must be >= 0");
      if ((m.input_weight.array() < 0).any()) w["input"].fail("weights must be >= 0");
      if (m.time_weight < 0) w["time"].fail("must be >= 0");
    }
  }
  m.substeps = static_cast<int>(root["substeps"].present() ? root["substeps"].integer(1, 100) : 1);

  m.goal_tolerance = VectorXd::Constant(n, kInf);
  m.goal_tolerance[m.position_x] = 0.05;
  m.goal_tolerance[m.position_z] = 0.05;
  m.planner_inputs = m.input_bounds;
  {
    const Field p = root["planner"];
    if (p.present()) {
      p.keys({"type", "iterations", "seconds", "seed", "steps", "goal_bias", "selection_radius", "pruning_radius",
              "input_bounds", "goal_tolerance", "sampling_bounds"});
      const std::string type = p["type"].present() ? p["type"].str() : "sst";
      m.use_planner = type != "none";
      if (m.use_planner) {
        try {
          m.planner.planner = parseKinoPlanner(type);
        } catch (const InputError&) {
          p["type"].fail("must be one of sst, rrt, none");
        }
      }
      if (p["iterations"].present()) m.planner.iterations = static_cast<unsigned>(p["iterations"].integer(1, 100000000));
      m.planner.seconds = p["seconds"].real(m.planner.seconds);
      if (!(m.planner.seconds > 0.0)) p["seconds"].fail("must be > 0");
      if (p["seed"].present()) m.planner.seed = static_cast<unsigned>(p["seed"].integer(0, 4294967295L));
      if (p["steps"].present()) {
        const auto st = p["steps"].reals(2);
        if (!(st[0] >= 1 && st[1] >= st[0] && st[0] == std::floor(st[0]) && st[1] == std::floor(st[1])))
          p["steps"].fail("must be [min, max] integers with 1 <= min <= max");
        m.planner.min_steps = static_cast<unsigned>(st[0]);
        m.planner.max_steps = static_cast<unsigned>(st[1]);
      }
      m.planner.goal_bias = p["goal_bias"].real(m.planner.goal_bias);
      if (m.planner.goal_bias < 0 || m.planner.goal_bias > 1) p["goal_bias"].fail("must be in [0, 1]");
      m.planner.selection_radius = p["selection_radius"].real(m.planner.selection_radius);
      m.planner.pruning_radius = p["pruning_radius"].real(m.planner.pruning_radius);
      if (!(m.planner.selection_radius > 0)) p["selection_radius"].fail("must be > 0");
      if (!(m.planner.pruning_radius > 0)) p["pruning_radius"].fail("must be > 0");
      namedRanges(p["input_bounds"], inames, m.planner_inputs);
      if ((m.planner_inputs.lower.array() < m.input_bounds.lower.array()).any() ||
          (m.planner_inputs.upper.array() > m.input_bounds.upper.array()).any() ||
          (m.planner_inputs.upper.array() <= m.planner_inputs.lower.array()).any())
        p["input_bounds"].fail("must lie inside the input bounds with lower < upper");
      if (p["goal_tolerance"].present()) {
        VectorXd tol = VectorXd::Constant(n, kInf);
        namedValues(p["goal_tolerance"], names, tol);
        if ((tol.array() <= 0).any()) p["goal_tolerance"].fail("must be > 0");
        m.goal_tolerance = tol;
      }
      if (p["sampling_bounds"].present()) {
        core::Box sb(VectorXd::Constant(n, -kInf), VectorXd::Constant(n, kInf));
        namedRanges(p["sampling_bounds"], names, sb);
        m.sampling_bounds = sb;
      }
    }
  }
  {
    const Field o = root["optimizer"];
    if (o.present()) {
      o.keys({"iterations", "seconds", "coarse_intervals", "hessian", "tolerance"});
      if (o["iterations"].present()) m.optimizer.max_iterations = static_cast<int>(o["iterations"].integer(1, 100000));
      m.optimizer.max_seconds = o["seconds"].real(m.optimizer.max_seconds);
      if (!(m.optimizer.max_seconds > 0)) o["seconds"].fail("must be > 0");
      if (o["coarse_intervals"].present())
        m.optimizer.coarse_intervals = static_cast<int>(o["coarse_intervals"].integer(2, 10000));
      if (o["hessian"].present()) {
        const std::string h = o["hessian"].str();
        if (h != "exact" && h != "limited-memory") o["hessian"].fail("must be exact or limited-memory");
        m.optimizer.exact_hessian = h == "exact";
      }
      m.optimizer.tolerance = o["tolerance"].real(m.optimizer.tolerance);
      if (!(m.optimizer.tolerance > 0)) o["tolerance"].fail("must be > 0");
    }
  }
  if (root["cells"].present()) {
    const Field c = root["cells"];
    if (!c.node.IsSequence() || c.node.size() == 0) c.fail("must be a non-empty list of node ids");
    for (std::size_t i = 0; i < c.node.size(); ++i) {
      const int id = static_cast<int>(c.at(i).integer(0, 1000000));
      if (!m.problem.graph.hasNode(id)) c.at(i).fail("is not a node of the problem's graph");
      m.cells.push_back(id);
    }
  }
  {
    const Field d = root["disturbance"];
    if (d.present()) {
      d.keys({"mode", "scale", "seed"});
      if (d["mode"].present()) m.disturbance.mode = d["mode"].str();
      if (m.disturbance.mode == "vertices") m.disturbance.mode = "vertex";  // accepted alias
      if (m.disturbance.mode != "none" && m.disturbance.mode != "uniform" && m.disturbance.mode != "vertex")
        d["mode"].fail("must be one of none, uniform, vertex");
      m.disturbance.scale = d["scale"].real(1.0);
      if (m.disturbance.scale < 0 || m.disturbance.scale > 1) d["scale"].fail("must be in [0, 1]");
      if (d["seed"].present()) m.disturbance.seed = static_cast<unsigned>(d["seed"].integer(0, 4294967295L));
    }
  }
  if (root["stage_weights"].present()) {
    // Rule (docs/decisions.md 41): the design certifies the problem's L_i, R_i; a phase may only
    // scale them by factors in (0, 1] per state and input, so every scheduled weight (and every
    // blend of two) is below the certified one and the decrease condition of (9) still holds.
    const Field sw = root["stage_weights"];
    sw.keys({"ramp", "phases"});
    m.stage_weights.ramp = sw["ramp"].real(0.0);
    if (m.stage_weights.ramp < 0.0) sw["ramp"].fail("must be >= 0 (s)");
    const Field ph = sw["phases"];
    if (!ph.present() || !ph.node.IsSequence() || ph.node.size() == 0) ph.fail("must be a non-empty list of phases");
    const auto factors = [&](const Field& f, const std::vector<std::string>& nm, VectorXd& v) {
      v = VectorXd::Ones(static_cast<Index>(nm.size()));
      if (!f.present()) return;
      f.requireMap();
      for (const auto& kv : f.node) {
        const std::string k = kv.first.Scalar();
        const Field e = f[k];
        const double x = e.real();
        if (!(x > 0.0 && x <= 1.0))
          e.fail("weight factors must be in (0, 1]: the design certifies the problem's weights L, R, and only "
                 "L' <= L, R' <= R keep the LMI (9) decrease condition (docs/decisions.md 41)");
        v[stateIndex(e, nm, k)] = x;
      }
    };
    for (std::size_t p = 0; p < ph.node.size(); ++p) {
      const Field f = ph.at(p);
      f.keys({"name", "from", "state", "input"});
      MissionWeightPhase w;
      w.line = f.line;
      w.name = f["name"].present() ? f["name"].str() : "phase " + std::to_string(p);
      if (p == 0) {
        w.start = f["from"].real(0.0);
        if (w.start != 0.0) f["from"].fail("the first phase must start at 0 s");
      } else {
        if (!f["from"].present()) f["from"].fail("is required for every phase but the first (s)");
        w.start = f["from"].real();
        const double prev = m.stage_weights.phases.back().start;
        if (!(w.start > prev) || w.start < prev + m.stage_weights.ramp)
          f["from"].fail("must be later than the previous phase's start by at least the ramp (" +
                         std::to_string(m.stage_weights.ramp) + " s)");
        if (w.start > m.max_duration) f["from"].fail("must not be after duration.max");
      }
      factors(f["state"], names, w.state_factor);
      factors(f["input"], inames, w.input_factor);
      m.stage_weights.phases.push_back(std::move(w));
    }
  }
  // Waypoints of the planned reference: positions (the workspace states) at fractions of the duration.
  if (root["waypoints"].present()) {
    const Field wp = root["waypoints"];
    const std::string& xn = names[static_cast<std::size_t>(m.position_x)];
    const std::string& zn = names[static_cast<std::size_t>(m.position_z)];
    if (!wp.node.IsSequence() || wp.node.size() == 0)
      wp.fail("must be a non-empty list of {at: fraction, " + xn + ": .., " + zn + ": .., tolerance: ..}");
    for (std::size_t i = 0; i < wp.node.size(); ++i) {
      const Field e = wp.at(i);
      e.keys({"at", xn, zn, "tolerance"});
      Waypoint w;
      w.at = e["at"].real();
      const double previous = m.waypoints.empty() ? 0.0 : m.waypoints.back().at;
      if (!(w.at > previous && w.at < 1.0))
        e["at"].fail("must lie in (0, 1) (a fraction of the duration) and increase along the list");
      w.x = e[xn].real();
      w.z = e[zn].real();
      w.tolerance = e["tolerance"].real(w.tolerance);
      if (!(w.tolerance >= 0.0)) e["tolerance"].fail("must be >= 0 (the half-width of the box around the position)");
      m.waypoints.push_back(w);
    }
  }
  // Goal changes in flight (issue 18): hover goals by position (the position states' names).
  {
    const std::string& xn = names[static_cast<std::size_t>(m.position_x)];
    const std::string& zn = names[static_cast<std::size_t>(m.position_z)];
    const auto position = [&](const Field& g, double& gx, double& gz, double dx, double dz) {
      g.keys({xn, zn});
      gx = g[xn].real(dx);
      gz = g[zn].real(dz);
      VectorXd goal = m.goal;  // the other states as the mission's goal
      goal[m.position_x] = gx;
      goal[m.position_z] = gz;
      const auto u = model.steadyStateInput(goal);
      VectorXd xdot(n);
      if (u) model.rhs(goal, *u, xdot);
      if (!u || xdot.lpNorm<Eigen::Infinity>() > 1e-9)
        g.fail("is not a hover steady state (altitudes are relative to the cruise altitude, z = 0; docs/decisions.md 4)");
    };
    const Field gc = root["goal_changes"];
    if (gc.present()) {
      if (!gc.node.IsSequence()) gc.fail("must be a list of {at: t, goal: {" + xn + ": .., " + zn + ": ..}}");
      for (std::size_t i = 0; i < gc.node.size(); ++i) {
        const Field e = gc.at(i);
        e.keys({"at", "goal"});
        GoalEvent ev;
        ev.line = e.line;
        ev.at = e["at"].real();
        if (ev.at < 0.0) e["at"].fail("must be >= 0 (s after the start of the flight)");
        if (!m.goal_events.empty() && ev.at < m.goal_events.back().at)
          e["at"].fail("goal changes must be listed by time");
        if (!e["goal"].present()) e["goal"].fail("is required");
        position(e["goal"], ev.x, ev.z, 0.0, 0.0);
        m.goal_events.push_back(ev);
      }
    }
    const Field mg = root["moving_goal"];
    if (mg.present()) {
      mg.keys({"from", "to", "every", "start", "end"});
      const double from = mg["from"].real(), to = mg["to"].real(), every = mg["every"].real();
      if (from < 0.0) mg["from"].fail("must be >= 0 (s)");
      if (!(to >= from)) mg["to"].fail("must be >= from");
      if (!(every > 0.0)) mg["every"].fail("must be > 0 (s)");
      double x0 = m.goal[m.position_x], z0 = m.goal[m.position_z], x1 = x0, z1 = z0;
      if (mg["start"].present()) position(mg["start"], x0, z0, x0, z0);
      if (!mg["end"].present()) mg["end"].fail("is required");
      position(mg["end"], x1, z1, x0, z0);
      std::vector<GoalEvent> steps;
      try {  // from, to and every are checked above: what is left is the step count (decision 147)
        steps = movingGoalEvents(from, to, every, x0, z0, x1, z1);
      } catch (const InputError& e) {
        mg["every"].fail(e.rule());
      }
      for (GoalEvent e : steps) {
        e.line = mg.line;
        m.goal_events.push_back(e);
      }
      std::stable_sort(m.goal_events.begin(), m.goal_events.end(),
                       [](const GoalEvent& a, const GoalEvent& b) { return a.at < b.at; });
    }
    const Field rp = root["replan"];
    if (rp.present()) {
      rp.keys({"deadline", "latency_margin", "warm_start", "max_retries", "iterations", "min_duration", "max_duration",
               "time_scale"});
      MissionReplan& r = m.replan;
      r.deadline = rp["deadline"].real(r.deadline);
      if (!(r.deadline > 0.0)) rp["deadline"].fail("must be > 0 (s)");
      r.latency_margin = rp["latency_margin"].real(r.latency_margin);
      if (r.latency_margin < 0.0) rp["latency_margin"].fail("must be >= 0 (s)");
      if (rp["warm_start"].present()) {
        const std::string w = rp["warm_start"].str();
        if (w != "true" && w != "false") rp["warm_start"].fail("must be true or false");
        r.warm_start = w == "true";
      }
      if (rp["max_retries"].present()) r.max_retries = static_cast<int>(rp["max_retries"].integer(0, 100));
      if (rp["iterations"].present()) r.iterations = static_cast<int>(rp["iterations"].integer(1, 100000));
      r.min_duration = rp["min_duration"].real(r.min_duration);
      if (!(r.min_duration > 0.0)) rp["min_duration"].fail("must be > 0 (s)");
      r.max_duration = rp["max_duration"].real(r.max_duration);
      if (r.max_duration != 0.0 && r.max_duration < r.min_duration)
        rp["max_duration"].fail("must be 0 (duration.max) or >= min_duration");
      r.time_scale = rp["time_scale"].real(r.time_scale);
      if (!(r.time_scale > 0.0) || r.time_scale > 100.0) rp["time_scale"].fail("must be in (0, 100] (wall s per simulated s)");
    }
  }
  return m;
}

Mission loadMission(const std::string& path) {
  return parseMission(core::readInputFile(path, "mission file"), path,
                      std::filesystem::path(path).parent_path().string());
}

}  // namespace tubewalk::planning
