#include "tubewalk/missions/mission_run.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "gnuplot.hpp"
#include "tubewalk/missions/progress.hpp"
#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/core/output_dir.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/planning/online_planner.hpp"
#include "tubewalk/planning/planner.hpp"
#include "tubewalk/runtime/mpc.hpp"
#include "tubewalk/runtime/scheduler.hpp"

namespace tubewalk::missions {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string fmt(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw InputError("", path, "cannot be written", path);
  out << text;
}

/// The reference's walk as runs of one node: (node, first sample, samples), in order.
struct WalkRun {
  int node = 0;
  int first = 0;
  int samples = 0;
};
std::vector<WalkRun> walkRuns(const std::vector<int>& walk) {
  std::vector<WalkRun> runs;
  for (std::size_t k = 0; k < walk.size(); ++k) {
    if (runs.empty() || runs.back().node != walk[k]) runs.push_back({walk[k], static_cast<int>(k), 0});
    ++runs.back().samples;
  }
  return runs;
}

/// Nodes visited and the shortest visit of a walk's runs (0 for an empty walk).
struct WalkCounts {
  std::size_t nodes = 0;
  int shortest = 0;
};
WalkCounts walkCounts(const std::vector<WalkRun>& runs) {
  std::set<int> nodes;
  WalkCounts c;
  c.shortest = runs.empty() ? 0 : runs.front().samples;
  for (const auto& r : runs) {
    nodes.insert(r.node);
    c.shortest = std::min(c.shortest, r.samples);
  }
  c.nodes = nodes.size();
  return c;
}

/// summary.json's `walk` (runs) and `dwell` (per node: samples, visits, shortest and longest visit).
void walkJson(const std::vector<int>& walk, json& sj) {
  const auto runs = walkRuns(walk);
  json jr = json::array();
  std::map<int, std::array<int, 4>> dwell;  // samples, visits, shortest, longest
  for (const auto& r : runs) {
    jr.push_back({{"node", r.node}, {"first_sample", r.first}, {"samples", r.samples}});
    const auto it = dwell.try_emplace(r.node, std::array<int, 4>{0, 0, r.samples, r.samples}).first;
    auto& d = it->second;
    d[0] += r.samples;
    d[1] += 1;
    d[2] = std::min(d[2], r.samples);
    d[3] = std::max(d[3], r.samples);
  }
  json jd = json::object();
  int shortest = runs.empty() ? 0 : runs.front().samples;
  for (const auto& [node, d] : dwell) {
    jd[std::to_string(node)] = {{"samples", d[0]}, {"visits", d[1]}, {"shortest_visit", d[2]}, {"longest_visit", d[3]}};
    shortest = std::min(shortest, d[2]);
  }
  sj["walk"] = jr;
  sj["dwell"] = jd;
  sj["nodes_visited"] = dwell.size();
  sj["shortest_visit"] = shortest;
}

json namedVector(const std::vector<std::string>& names, const VectorXd& v) {
  json o = json::object();
  for (std::size_t i = 0; i < names.size() && static_cast<Index>(i) < v.size(); ++i) o[names[i]] = v[static_cast<Index>(i)];
  return o;
}

/// D scaled about its centre by `scale`.
core::Box scaledBox(const core::Box& b, double scale) {
  if (b.dim() == 0) return b;
  const VectorXd c = b.center();
  const VectorXd r = 0.5 * b.width() * scale;
  return core::Box(c - r, c + r);
}

runtime::DisturbanceMode missionMode(const std::string& s) {
  if (s == "none") return runtime::DisturbanceMode::kNone;
  if (s == "vertices" || s == "vertex") return runtime::DisturbanceMode::kVertex;
  return runtime::DisturbanceMode::kUniform;
}

/// Uniform sample of an H-polytope by rejection in its bounding box. Returns false when no
/// sample was accepted within the budget.
bool samplePolytope(const core::HPolytope& P, const core::Box& box, std::mt19937_64& rng, VectorXd& out,
                    const core::HPolytope* also = nullptr) {
  const Index n = box.dim();
  std::uniform_real_distribution<double> U(0.0, 1.0);
  out.resize(n);
  for (int t = 0; t < 20000; ++t) {
    for (Index i = 0; i < n; ++i) out[i] = box.lower[i] + U(rng) * (box.upper[i] - box.lower[i]);
    if ((P.rows() == 0 || P.contains(out)) && (also == nullptr || also->rows() == 0 || also->contains(out))) return true;
  }
  out.setZero();
  return false;
}

/// `--no-sets` on a design that has tube sets (certified or not): the flight uses none of them
/// (untightened ΔX and U, no tube start, no X_f), and the certification report says so. The LMI
/// links (model family, decrease (9)) are kept as they were proved.
void dropTubeSets(core::DesignArtifact& d) {
  d.sets = core::TubeSets{};
  for (core::NodeDesign& nd : d.nodes) {
    nd.disturbance = core::Box{};
    nd.disturbance_parts.clear();
    nd.terminal_set = core::HPolytope{};
    nd.input_tightening.resize(0);
    nd.tube_offsets.resize(0);
    nd.tightened_state = core::HPolytope{};
  }
  core::CertificationReport rep;
  for (const core::CertificationLink& l : d.certification.links)
    if (l.name.rfind("Jacobian polytopes", 0) == 0 || l.name.rfind("LMI decrease", 0) == 0) rep.links.push_back(l);
  core::CertificationLink none;
  none.name = "tube sets (W, Z_x, tightening, X_f)";
  none.method = "not computed";
  none.detail = "flown with --no-sets: the design's tube sets are not used (untightened constraints); no robust constraint "
                "satisfaction or recursive feasibility";
  rep.links.push_back(none);
  rep.close();
  d.certification = std::move(rep);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Preparation: design (or reuse) and plan.

int prepareMission(const PrepareOptions& o, PreparedMission& out, std::string* why) {
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  out.mission = planning::loadMission(o.mission_path);
  const planning::Mission& m = out.mission;
  const std::string& hash = m.problem.hash;

  bool have = false;
  if (!o.design_path.empty()) {
    core::DesignArtifact d = core::readDesignArtifact(o.design_path);
    if (d.problem_hash != hash)
      throw InputError("--design", o.design_path,
                       "was designed for problem hash " + d.problem_hash + ", but " + m.problem_file + " has " + hash);
    out.design = std::move(d);
    out.design_origin = "reused " + o.design_path;
    if (o.no_sets && (out.design.sets.computed || out.design.sets.rpi.rows() > 0)) {
      dropTubeSets(out.design);
      out.design_origin += " without its tube sets (--no-sets)";
    }
    have = true;
  } else if (!o.cache_dir.empty() && fs::exists(fs::path(o.cache_dir) / "design.json")) {
    const std::string cached = (fs::path(o.cache_dir) / "design.json").string();
    const std::string cached_name =
        o.cache_name.empty() ? cached : (fs::path(o.cache_name) / "design.json").string();
    try {
      core::DesignArtifact d = core::readDesignArtifact(cached);
      // --no-sets reuses only a design without sets; a cache written before the certification
      // report existed (decision 51) is designed anew rather than flown as uncertified.
      if (d.problem_hash == hash && d.sets.computed == !o.no_sets && !d.certification.links.empty()) {
        out.design = std::move(d);
        out.design_origin = "reused " + cached_name;
        have = true;
      } else {
        say("design: " + cached_name + (d.problem_hash != hash ? " belongs to another problem (hash " + d.problem_hash + ")"
                                   : d.certification.links.empty() ? std::string(" has no certification report")
                                                                   : std::string(d.sets.computed ? " has tube sets" : " has no tube sets")) +
            ", designing anew");
      }
    } catch (const InputError& e) {
      say(std::string("design: ignoring unreadable ") + e.what());
    }
  }
  if (have) {
    say("design: " + out.design_origin + " (problem hash " + hash + ")");
  } else {
    say("design: solving LMI (9) and the tube sets for " + m.problem_file);
    design::DesignRunOptions dro;
    dro.compute_sets = !o.no_sets;
    const design::DesignResult r = design::designProblem(m.problem, dro);
    out.design = r.artifact;
    out.design_origin = "designed";
    out.design_seconds = r.seconds;
    out.design_summary = design::summarizeDesign(r);
    if (!r.sets_summary.empty()) out.design_summary += "\n" + r.sets_summary;
  }
  if (o.write_outputs && !o.cache_dir.empty())
    core::writeDesignArtifact(out.design, (fs::path(o.cache_dir) / "design.json").string());
  if (!out.design.feasible) {
    if (why) *why = "design is not certified: " + (out.design.diagnosis.empty() ? std::string("see design.json") : out.design.diagnosis);
    return 3;
  }
  if (out.design.sets.computed && !out.design.sets.certified) {
    if (why)
      *why = "tube sets are not certified: " + out.design.sets.message +
             " (fly without them, untightened and not certified: --no-sets)";
    return 3;
  }

  say("plan: " + std::string(m.use_planner ? "kinodynamic planner + " : "") + "Ipopt multiple shooting");
  const planning::PlanResult pr = planning::planMission(m, &out.design);
  out.plan_seconds = pr.plan_seconds + pr.refine_seconds;
  if (pr.status != planning::PlanStatus::kOk) {
    if (why) *why = "no reference: " + planning::toString(pr.status) + ": " + pr.message;
    return 3;
  }
  out.reference = pr.reference;
  for (const std::string& w : pr.warnings) say("plan: warning: " + w);
  if (!m.stage_weights.phases.empty()) {
    // Validate the weight schedule against the design and the planned duration before any flight.
    const runtime::Scheduler check(out.design, out.reference, "reference.csv", weightSchedule(m));
    say("weights: " + std::to_string(m.stage_weights.phases.size()) + " stage-weight phases, ramp " +
        fmt(m.stage_weights.ramp) + " s, every weight below the certified L_i, R_i");
  }
  if (o.write_outputs && !o.cache_dir.empty())
    core::writeReference(out.reference, (fs::path(o.cache_dir) / "reference.csv").string());
  say("plan: " + std::to_string(out.reference.size()) + " samples, " +
      fmt(out.reference.t.back() - out.reference.t.front(), "%.2f") + " s, max dynamics residual " +
      fmt(pr.check.max_dynamics_residual, "%.1e"));
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Flights.

runtime::WeightSchedule weightSchedule(const planning::Mission& m) {
  runtime::WeightSchedule ws;
  ws.file = m.file;
  ws.ramp = m.stage_weights.ramp;
  for (const auto& ph : m.stage_weights.phases) {
    runtime::WeightPhase w;
    w.name = ph.name;
    w.start = ph.start;
    w.state_factor = ph.state_factor;
    w.input_factor = ph.input_factor;
    w.line = ph.line;
    ws.phases.push_back(std::move(w));
  }
  return ws;
}

VectorXd stateErrorBound(const PreparedMission& p) { return p.mission.problem.bounds.state_error; }

VectorXd rpiHalfWidths(const core::DesignArtifact& d) {
  if (d.sets.rpi.rows() == 0) return {};
  design::GlpkLpSolver lp;
  const core::Box b = d.sets.rpi.boundingBox(lp);
  return b.upper.cwiseAbs().cwiseMax(b.lower.cwiseAbs());
}

VectorXd sampleAdmissibleError(const PreparedMission& p, std::uint64_t seed) {
  const core::DesignArtifact& d = p.design;
  const Index n = static_cast<Index>(d.state_names.size());
  std::mt19937_64 rng(seed);
  if (d.sets.rpi.rows() == 0) {
    const VectorXd r = 0.1 * stateErrorBound(p);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    VectorXd e(n);
    for (Index i = 0; i < n; ++i) e[i] = r[i] * U(rng);
    return e;
  }
  design::GlpkLpSolver lp;
  VectorXd e, xbar = VectorXd::Zero(n);
  const core::NodeDesign* first = d.node(p.reference.node.front());
  // Per-node tubes (decision 131): the tube of the first node of the walk.
  const core::HPolytope Z0 = d.sets.tube == "per_node" && first != nullptr && first->tube_offsets.size() == d.sets.rpi.rows()
                                 ? core::HPolytope(d.sets.rpi.H, first->tube_offsets)
                                 : d.sets.rpi;
  samplePolytope(Z0, Z0.boundingBox(lp), rng, e);
  if (first != nullptr && first->terminal_set.rows() > 0) {
    try {
      const core::Box fb = first->terminal_set.boundingBox(lp);
      samplePolytope(first->terminal_set, fb, rng, xbar,
                     d.sets.tube == "per_node" && first->tightened_state.rows() > 0 ? &first->tightened_state
                                                                                    : &d.sets.tightened_state);
    } catch (const std::exception&) {
      xbar.setZero();
    }
  }
  return e + xbar;
}

FlightStats fly(const PreparedMission& p, const core::DesignArtifact& design, const FlightConfig& cfg,
                runtime::SimulationLog* log) {
  const graph::Problem& pr = p.mission.problem;
  runtime::TubeMpcOptions mo;
  mo.input_limits = pr.bounds.input_limits;
  mo.state_error_bound = pr.bounds.state_error;
  runtime::TubeMpc mpc(runtime::Scheduler(design, p.reference, "reference.csv", weightSchedule(p.mission)), mo);
  const runtime::Scheduler& s = mpc.scheduler();
  const int n = s.stateDim();
  const int m = s.inputDim();

  std::map<std::string, double> params = pr.model->parameters();
  if (cfg.plant_coriolis && params.count("coriolis")) params["coriolis"] = *cfg.plant_coriolis ? 1.0 : 0.0;
  std::shared_ptr<const core::ContinuousModel> plant_model = core::makeModel(pr.model->name(), params);
  runtime::PlantOptions po;
  po.substeps = cfg.plant_substeps;
  po.disturbance = cfg.disturbance_scale > 0.0 ? cfg.disturbance : runtime::DisturbanceMode::kNone;
  po.disturbance_box = scaledBox(pr.bounds.disturbance, cfg.disturbance_scale);
  po.seed = cfg.seed;
  po.input_limits = mpc.inputLimits();
  runtime::Plant plant(plant_model, design.sample_time, po);

  const VectorXd bound = pr.bounds.state_error;
  const core::HPolytope& Z = design.sets.rpi;
  long steps = s.length() + cfg.extra_samples;
  FlightStats st;
  // Goal changes in flight: the loop in wall time beside the online planner (issue 18).
  const bool online = !p.mission.goal_events.empty();
  std::unique_ptr<core::ReferenceExchange> ex;
  std::unique_ptr<planning::OnlinePlanner> planner;
  using Clock = std::chrono::steady_clock;
  Clock::duration period{};
  if (online) {
    if (!s.weightSchedule().empty())
      throw InputError("goal_changes", std::to_string(p.mission.goal_events.size()) + " events",
                       "replanning in flight needs the design's stage weights (no stage_weights schedule): the schedule's "
                       "weights are computed per sample of the first reference, an adopted one has other samples "
                       "(docs/decisions.md 111)",
                       p.mission.file);
    // Longest spliced reference: a splice after the last event (plus retries' latency) and a
    // segment of the longest duration.
    const double longest = p.mission.goal_events.back().at + 60.0 +
                           (p.mission.replan.max_duration > 0.0 ? p.mission.replan.max_duration : p.mission.max_duration);
    const int capacity = static_cast<int>(std::ceil(longest / design.sample_time)) + s.length();
    ex = std::make_unique<core::ReferenceExchange>(n, m, capacity);
    planner = std::make_unique<planning::OnlinePlanner>(p.mission, design, p.reference, *ex, p.mission.goal_events,
                                                        planning::onlinePlannerOptions(p.mission));
    period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(design.sample_time * p.mission.replan.time_scale));
    st.online = true;
  }
  st.max_abs_error = VectorXd::Zero(n);
  st.max_abs_rpi_error = VectorXd::Zero(n);
  st.max_abs_nominal_start = VectorXd::Zero(n);
  st.solve_us.reserve(static_cast<std::size_t>(steps));
  if (log != nullptr) {
    *log = runtime::SimulationLog{};
    log->state_names = design.state_names;
    log->input_names = design.input_names;
  }
  VectorXd x = s.xRef(0);
  if (cfg.initial_error.size() == n) x += cfg.initial_error;
  VectorXd u(m), ua(m), d(n), xn(n), dx(n), e(n), du(m);
  if (planner) planner->start();
  const runtime::RealtimeThreadScope rt(online);
  st.realtime = rt.active();
  const auto start = Clock::now();
  for (long k = 0; k < steps; ++k) {
    Clock::time_point slot, t0;
    if (online) {
      slot = start + k * period;
      std::this_thread::sleep_until(slot);
      t0 = Clock::now();
      ex->publishSample(k);
      bool adopted = false;
      const core::Refusal why = mpc.pickUp(*ex, k, &adopted);
      st.max_pickup_seconds = std::max(st.max_pickup_seconds, std::chrono::duration<double>(Clock::now() - t0).count());
      if (why != core::Refusal::kNone) ++st.offers_refused;
      if (adopted) steps = std::max(steps, static_cast<long>(s.length()) + cfg.extra_samples);
    }
    const runtime::StepResult r = mpc.step(k, x, u);
    if (online) {
      const auto t1 = Clock::now();
      st.max_step_seconds = std::max(st.max_step_seconds, std::chrono::duration<double>(t1 - t0).count());
      if (t1 > slot + period) ++st.missed_deadlines;
    }
    core::wrappedError<double>(x, s.xRef(k), s.angleStates(), dx);
    st.max_abs_error = st.max_abs_error.cwiseMax(dx.cwiseAbs());
    if (bound.size() == n && ((dx.cwiseAbs() - bound).array() > 1e-9).any()) ++st.state_violations;
    if (r.saturated) ++st.input_violations;
    const bool usable = r.status == runtime::StepStatus::kOptimal || r.status == runtime::StepStatus::kSuboptimal;
    if (usable) {
      const auto& xbar0 = mpc.solution().x[0];
      st.max_abs_nominal_start = st.max_abs_nominal_start.cwiseMax(xbar0.cwiseAbs());
      if (xbar0.lpNorm<Eigen::Infinity>() > 1e-9) ++st.nominal_moved;
      e = dx - xbar0;
      st.max_abs_rpi_error = st.max_abs_rpi_error.cwiseMax(e.cwiseAbs());
      // Per-node tubes (decision 131): the tube of the node flown at k.
      const VectorXd& zh = design.sets.tube == "per_node" ? s.node(k).tube_offsets : Z.h;
      if (Z.rows() > 0 && ((Z.H * e - zh).array() > 1e-7).any()) ++st.tube_exits;
    }
    switch (r.status) {
      case runtime::StepStatus::kOptimal: ++st.optimal; break;
      case runtime::StepStatus::kSuboptimal: ++st.suboptimal; break;
      case runtime::StepStatus::kFallback: ++st.fallback; break;
      case runtime::StepStatus::kInvalidMeasurement: ++st.invalid; break;
    }
    st.iterations_max = std::max(st.iterations_max, r.iterations);
    st.solve_us.push_back(1e6 * r.solve_seconds);
    plant.step(x, u, xn, &ua, &d);
    du = ua - s.uRef(k);
    st.cost += dx.dot(s.stateWeight(k) * dx) + du.dot(s.inputWeight(k) * du);
    if (log != nullptr) {
      log->t.push_back(s.time(k));
      log->x.push_back(x);
      log->x_ref.push_back(s.xRef(k));
      log->u.push_back(ua);
      log->u_ref.push_back(s.uRef(k));
      log->disturbance.push_back(d);
      log->node.push_back(r.node);
      log->status.push_back(r.status);
      log->qp_status.push_back(r.qp_status);
      log->iterations.push_back(r.iterations);
      log->solve_seconds.push_back(r.solve_seconds);
      runtime::appendNominal(*log, mpc, r);
    }
    x = xn;
    st.final_error = dx;
  }
  st.samples = static_cast<int>(steps);
  if (online) {
    ex->close();
    planner->join();
    st.replans = planner->records();
  }
  return st;
}

std::string replanningJson(const FlightStats& st) {
  json j;
  j["missed_loop_deadlines"] = st.missed_deadlines;
  j["max_step_ms"] = 1e3 * st.max_step_seconds;
  j["max_pickup_us"] = 1e6 * st.max_pickup_seconds;
  j["offers_refused"] = st.offers_refused;
  j["loop_sched_fifo"] = st.realtime;
  json ev = json::array();
  for (const auto& r : st.replans) {
    json e;
    e["at"] = r.event.at;
    e["goal"] = {r.event.x, r.event.z};
    e["adopted"] = r.adopted;
    e["superseded"] = r.superseded;
    e["attempts"] = r.attempts;
    e["event_sample"] = r.event_sample;
    e["splice_sample"] = r.splice_sample;
    e["answer_sample"] = r.answer_sample;
    e["adoption_delay_s"] = r.delay_seconds;
    e["splice_delay_s"] = r.splice_delay_seconds;
    e["latency_wall_s"] = r.latency_seconds;
    e["solve_wall_s"] = r.solve_seconds;
    e["refusal"] = core::toString(r.refusal);
    e["status"] = planning::toString(r.status);
    e["message"] = r.message;
    ev.push_back(e);
  }
  j["events"] = ev;
  return j.dump();
}

// ---------------------------------------------------------------------------------------------
// Plots.

namespace {

struct PlotContext {
  const PreparedMission* p;
  std::string dir;
  std::string log_csv;
  std::vector<std::string> errors;  ///< plots that failed, with reasons
};

std::string terminal(int w, int h) {
  return "set terminal pngcairo size " + std::to_string(w) + "," + std::to_string(h) +
         " enhanced font 'sans,10'\nset datafile separator ','\nset grid\n";
}

/// Axis label "name [unit]" of a state or input (the model's units; none: the name alone).
std::string axisLabel(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + " [" + unit + "]";
}

/// gnuplot text literal without enhanced-text surprises in user names (underscores stay literal).
std::string gpLabel(const std::string& s) {
  std::string q = "'";
  for (char ch : s) {
    if (ch == '\'') q += "''";
    else if (ch == '_' || ch == '^' || ch == '{' || ch == '}' || ch == '@' || ch == '&' || ch == '~') q += std::string("\\") + ch;
    else q += ch;
  }
  return q + "'";
}

/// Range [lo, hi] padded by 6 % (at least `floor`) so that lines at lo and hi lie inside the frame.
struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  [[nodiscard]] std::string text(double floor = 1e-6) const {
    double a = lo, b = hi;
    if (!(a <= b)) a = -1.0, b = 1.0;
    const double pad = std::max(0.06 * (b - a), floor);
    std::ostringstream o;  // (ostringstream: GCC 12 -Wrestrict false positive on "[" + string)
    o << '[' << fmt(a - pad, "%.9g") << ':' << fmt(b + pad, "%.9g") << ']';
    return o.str();
  }
};

void plotAll(PlotContext& c, const FlightStats& st, const runtime::SimulationLog& log, bool certified) {
  const auto& d = c.p->design;
  const graph::Problem& pr = c.p->mission.problem;
  const int n = static_cast<int>(d.state_names.size());
  const int m = static_cast<int>(d.input_names.size());
  const std::size_t K = log.t.size();
  // log.csv columns (1-based, runtime::toCsv): t, x, x_ref, u, u_ref, node, status, qp_status,
  // iterations, solve_time, x̄₀, ū₀.
  const auto col_x = [&](int i) { return 2 + i; };
  const auto col_xref = [&](int i) { return 2 + n + i; };
  const auto col_u = [&](int i) { return 2 + 2 * n + i; };
  const auto col_uref = [&](int i) { return 2 + 2 * n + m + i; };
  const int col_node = 2 + 2 * n + 2 * m;
  const auto col_xbar = [&](int i) { return col_node + 5 + i; };
  const auto col_ubar = [&](int i) { return col_node + 5 + n + i; };
  const bool nominal = log.x_nominal.size() == K;
  const std::string trange =
      K > 0 ? "set xrange [" + fmt(log.t.front(), "%.9g") + ":" + fmt(std::max(log.t.back(), log.t.front() + 1e-6), "%.9g") + "]\n"
            : std::string();
  const std::string L = "'log.csv'";
  const int px = c.p->mission.position_x, pz = c.p->mission.position_z;
  const auto sname = [&](int i) { return d.state_names[static_cast<std::size_t>(i)]; };
  const auto sunit = [&](int i) {
    const auto& s = pr.model->states();
    return static_cast<std::size_t>(i) < s.size() ? s[static_cast<std::size_t>(i)].unit : std::string();
  };
  const auto uunit = [&](int j) {
    const auto& s = pr.model->inputs();
    return static_cast<std::size_t>(j) < s.size() ? s[static_cast<std::size_t>(j)].unit : std::string();
  };
  auto run = [&](const std::string& name, const std::string& script) {
    std::string why;
    const std::string gp = name.substr(0, name.size() - 4) + ".gp";
    if (!runGnuplotIn(c.dir, gp, script, &why)) c.errors.push_back(name + ": " + why);
  };
  // The tube: x_ref + x̄₀ ⊕ Z_x, drawn with the outer box of Z_x (exact per axis).
  VectorXd zlo, zhi;
  if (d.sets.rpi.rows() > 0 && d.sets.rpi.dim() == n) {
    design::GlpkLpSolver lp;
    try {
      const core::Box zb = d.sets.rpi.boundingBox(lp);
      zlo = zb.lower, zhi = zb.upper;
    } catch (const std::exception& e) {
      c.errors.push_back(std::string("tube: the outer box of Z_x: ") + e.what());
    }
  }
  const bool tube = nominal && zlo.size() == n;
  const VectorXd bound = stateErrorBound(*c.p);
  const bool have_bound = bound.size() == n;
  const std::string tube_fill = "fc rgb '#ff7f0e' fs transparent solid 0.25 noborder";
  auto nom = [&](int i) {  // gnuplot expression of the nominal state x_ref + x̄₀
    return "($" + std::to_string(col_xref(i)) + "+$" + std::to_string(col_xbar(i)) + ")";
  };
  auto nomShift = [&](int i, double off) {
    return "($" + std::to_string(col_xref(i)) + "+$" + std::to_string(col_xbar(i)) + "+(" + fmt(off, "%.9g") + "))";
  };

  {  // trajectory.png: the x–z path (equal scales) with the tube, and the altitude over time
    std::ostringstream s;
    s << terminal(1200, 900) << "set output 'trajectory.png'\n";
    s << "set multiplot title " << gpLabel(std::string("reference (dashed), flown (blue)") +
                                           (tube ? ", nominal x_ref + xbar_0 (orange) in its tube xbar_0 + Z_x" : "") +
                                           (certified ? "" : " - not certified"))
      << "\n";
    int obj = 1;
    Range rx, rz;
    for (const auto& o : c.p->mission.obstacles) {
      if (o.shape == planning::Obstacle::Shape::kCircle)
        s << "set object " << obj++ << " circle at " << o.cx << "," << o.cz << " size " << o.radius
          << " fc rgb '#cccccc' fs solid 0.6 noborder\n";
      else
        s << "set object " << obj++ << " rect from " << o.cx - o.hx << "," << o.cz - o.hz << " to " << o.cx + o.hx
          << "," << o.cz + o.hz << " fc rgb '#cccccc' fs solid 0.6 noborder\n";
      const double ex = o.shape == planning::Obstacle::Shape::kCircle ? o.radius : o.hx;
      const double ez = o.shape == planning::Obstacle::Shape::kCircle ? o.radius : o.hz;
      rx.add(o.cx - ex), rx.add(o.cx + ex), rz.add(o.cz - ez), rz.add(o.cz + ez);
    }
    for (std::size_t k = 0; k < K; ++k) {
      rx.add(log.x[k][px]), rz.add(log.x[k][pz]), rx.add(log.x_ref[k][px]), rz.add(log.x_ref[k][pz]);
      if (tube) {
        rx.add(log.x_ref[k][px] + log.x_nominal[k][px] + zlo[px]), rx.add(log.x_ref[k][px] + log.x_nominal[k][px] + zhi[px]);
        rz.add(log.x_ref[k][pz] + log.x_nominal[k][pz] + zlo[pz]), rz.add(log.x_ref[k][pz] + log.x_nominal[k][pz] + zhi[pz]);
      }
    }
    // Equal scales: both ranges get the larger extent.
    const double span = std::max({rx.hi - rx.lo, rz.hi - rz.lo, 0.1});
    const double pad = 0.05 * span;
    const double xc = 0.5 * (rx.lo + rx.hi), zc = 0.5 * (rz.lo + rz.hi);
    const double wx = 0.5 * (rx.hi - rx.lo) + pad, wz = std::max(0.5 * (rz.hi - rz.lo) + pad, 0.05 * span);
    s << "set origin 0,0.38\nset size 1,0.57\nset size ratio -1\n";
    s << "set xrange [" << fmt(xc - wx, "%.9g") << ":" << fmt(xc + wx, "%.9g") << "]\nset yrange ["
      << fmt(zc - wz, "%.9g") << ":" << fmt(zc + wz, "%.9g") << "]\n";
    s << "set xlabel " << gpLabel(axisLabel(sname(px), sunit(px))) << "\nset ylabel "
      << gpLabel(axisLabel(sname(pz), sunit(pz))) << "\nset title 'x-z path (equal scales)'\nset key outside right\n";
    s << "plot ";
    if (tube)
      s << L << " every 2::1 using " << nom(px) << ":" << nom(pz) << ":" << nomShift(px, zlo[px]) << ":"
        << nomShift(px, zhi[px]) << ":" << nomShift(pz, zlo[pz]) << ":" << nomShift(pz, zhi[pz])
        << " with boxxyerror fc rgb '#ffd2a6' fs solid 1.0 noborder title 'tube xbar_0 + Z_x (union of the boxes)', " << L
        << " every ::1 using " << nom(px) << ":" << nom(pz) << " with lines lw 1.5 lc rgb '#ff7f0e' title 'nominal', ";
    s << L << " every ::1 using " << col_xref(px) << ":" << col_xref(pz)
      << " with lines dt 2 lw 2 lc rgb 'black' title 'reference', " << L << " every ::1 using " << col_x(px) << ":"
      << col_x(pz) << " with lines lw 2 lc rgb '#1f77b4' title 'flown'\n";
    s << "unset object\nset size noratio\nset origin 0,0\nset size 1,0.36\nset autoscale x\nset key inside right\n";
    {
      Range r;
      for (std::size_t k = 0; k < K; ++k) {
        r.add(log.x[k][pz]), r.add(log.x_ref[k][pz]);
        if (have_bound) r.add(log.x_ref[k][pz] - bound[pz]), r.add(log.x_ref[k][pz] + bound[pz]);
        if (tube) r.add(log.x_ref[k][pz] + log.x_nominal[k][pz] + zlo[pz]), r.add(log.x_ref[k][pz] + log.x_nominal[k][pz] + zhi[pz]);
      }
      s << "set yrange " << r.text() << "\n";
    }
    s << "set title " << gpLabel(sname(pz) + " over time") << "\nset xlabel 't [s]'\n" << trange << "plot ";
    if (tube)
      s << L << " every ::1 using 1:" << nomShift(pz, zlo[pz]) << ":" << nomShift(pz, zhi[pz]) << " with filledcurves "
        << tube_fill << " title 'tube', ";
    if (have_bound)
      s << L << " every ::1 using 1:($" << col_xref(pz) << "-" << fmt(bound[pz], "%.9g") << ") with lines lc rgb 'red' title "
        << gpLabel(certified ? "guaranteed bound dX" : "constraint dX") << ", " << L << " every ::1 using 1:($"
        << col_xref(pz) << "+" << fmt(bound[pz], "%.9g") << ") with lines lc rgb 'red' notitle, ";
    s << L << " every ::1 using 1:" << col_xref(pz) << " with lines dt 2 lw 2 lc rgb 'black' title 'reference', " << L
      << " every ::1 using 1:" << col_x(pz) << " with lines lw 2 lc rgb '#1f77b4' title 'flown'\n";
    s << "unset multiplot\n";
    run("trajectory.png", s.str());
  }
  // The walk: distinct node ids as tick labels.
  std::vector<int> ids(log.node.begin(), log.node.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  {  // cells.png: the workspace path with every sample coloured by its node (cell of the walk)
    std::ostringstream s;
    s << terminal(1000, 900) << "set output 'cells.png'\n";
    s << "set title " << gpLabel(std::string("flown path coloured by node (cell of the walk), reference dashed") +
                                 (certified ? "" : " - not certified"))
      << "\nset size ratio -1\nset key outside right title 'node'\n";
    s << "set xlabel " << gpLabel(axisLabel(sname(px), sunit(px))) << "\nset ylabel "
      << gpLabel(axisLabel(sname(pz), sunit(pz))) << "\n";
    s << "plot " << L << " every ::1 using " << col_xref(px) << ":" << col_xref(pz)
      << " with lines dt 2 lw 1 lc rgb 'black' title 'reference'";
    static const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                                           "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
    for (std::size_t i = 0; i < ids.size(); ++i)
      s << ", " << L << " every ::1 using ($" << col_node << "==" << ids[i] << " ? $" << col_x(px) << " : 1/0):"
        << col_x(pz) << " with points pt 7 ps 0.7 lc rgb '" << kColours[i % 10] << "' title '" << ids[i] << "'";
    s << "\n";
    run("cells.png", s.str());
  }
  const auto walkPanel = [&](std::ostringstream& s) {
    s << "set title 'walk: node {/Symbol s}(k) of the scheduler'\nset xlabel 't [s]'\n" << trange << "set ylabel 'node'\nset ytics (";
    for (std::size_t i = 0; i < ids.size(); ++i)
      s << (i ? ", " : "") << "'" << ids[i] << "' " << (ids.size() <= 64 ? static_cast<int>(i) : ids[i]);
    s << ")\nset yrange [-0.5:" << (ids.size() <= 64 ? static_cast<double>(ids.size()) - 0.5 : (ids.empty() ? 1 : ids.back()) + 0.5)
      << "]\n";
    // Node ids as rows 0, 1, 2, … (ids such as 0, 1, 63 would leave the axis empty in between).
    std::ostringstream rs;  // (ostringstream: GCC 12 -Wrestrict false positive on "…" + string)
    if (ids.size() <= 64) {
      rs << '(';
      for (std::size_t i = 0; i < ids.size(); ++i) rs << '$' << col_node << "==" << ids[i] << '?' << i << ':';
      rs << "NaN)";
    } else {
      rs << col_node;
    }
    const std::string row = rs.str();
    s << "plot " << L << " every ::1 using 1:" << row << " with steps lw 2 lc rgb '#2ca02c' notitle\nset ytics auto\n";
  };
  {  // states.png: per state the reference, the flight, the tube around the nominal and x_ref ⊕ ΔX; the walk below
    const int cols = 2, rows = (n + 1) / 2;
    const double h = 1.0 / (rows + 1) * 0.95;
    std::ostringstream s;
    s << terminal(1100, 260 * (rows + 1)) << "set output 'states.png'\n";
    s << "set multiplot title " << gpLabel(std::string("states: reference (dashed), flown (blue), ") +
                                           (tube ? "nominal (orange) in its tube xbar_0 + Z_x, " : "") +
                                           (certified ? "guaranteed bound x_ref + dX (red)" : "constraint x_ref + dX (red; not certified)"))
      << "\n";
    for (int i = 0; i < n; ++i) {
      Range r;
      for (std::size_t k = 0; k < K; ++k) {
        r.add(log.x[k][i]), r.add(log.x_ref[k][i]);
        if (have_bound) r.add(log.x_ref[k][i] - bound[i]), r.add(log.x_ref[k][i] + bound[i]);
        if (tube) r.add(log.x_ref[k][i] + log.x_nominal[k][i] + zlo[i]), r.add(log.x_ref[k][i] + log.x_nominal[k][i] + zhi[i]);
      }
      s << "set origin " << (i % cols) * 0.5 << "," << fmt(1.0 - 0.05 - (i / cols + 1) * h, "%.6g") << "\nset size 0.5,"
        << fmt(h, "%.6g") << "\n";
      s << "set title " << gpLabel(sname(i)) << "\nset xlabel 't [s]'\n" << trange << "set ylabel " << gpLabel(axisLabel(sname(i), sunit(i)))
        << "\nset yrange " << r.text() << "\nplot ";
      if (tube)
        s << L << " every ::1 using 1:" << nomShift(i, zlo[i]) << ":" << nomShift(i, zhi[i]) << " with filledcurves "
          << tube_fill << " notitle, " << L << " every ::1 using 1:" << nom(i) << " with lines lw 1 lc rgb '#ff7f0e' notitle, ";
      if (have_bound)
        s << L << " every ::1 using 1:($" << col_xref(i) << "-" << fmt(bound[i], "%.9g") << ") with lines lc rgb 'red' notitle, "
          << L << " every ::1 using 1:($" << col_xref(i) << "+" << fmt(bound[i], "%.9g") << ") with lines lc rgb 'red' notitle, ";
      s << L << " every ::1 using 1:" << col_xref(i) << " with lines dt 2 lw 2 lc rgb 'black' notitle, " << L
        << " every ::1 using 1:" << col_x(i) << " with lines lw 1.5 lc rgb '#1f77b4' notitle\n";
    }
    s << "set origin 0,0\nset size 1," << fmt(h, "%.6g") << "\n";
    walkPanel(s);
    s << "unset multiplot\n";
    run("states.png", s.str());
  }
  {  // inputs.png with the limits U inside the frame and the nominal input u_ref + ū₀
    const core::Box& U = pr.bounds.input_limits;
    std::ostringstream s;
    s << terminal(1000, 300 * m) << "set output 'inputs.png'\n";
    s << "set multiplot layout " << m << ",1 title "
      << gpLabel(std::string("inputs: reference (dashed), applied (blue), ") + (nominal ? "nominal u_ref + ubar_0 (orange), " : "") +
                 "limits U (red)")
      << "\n";
    for (int j = 0; j < m; ++j) {
      Range r;
      for (std::size_t k = 0; k < K; ++k) {
        r.add(log.u[k][j]), r.add(log.u_ref[k][j]);
        if (nominal && log.u_nominal[k].size() == m) r.add(log.u_ref[k][j] + log.u_nominal[k][j]);
      }
      if (U.dim() == m) r.add(U.lower[j]), r.add(U.upper[j]);
      s << "set title " << gpLabel(d.input_names[static_cast<std::size_t>(j)]) << "\nset xlabel 't [s]'\n" << trange << "set ylabel "
        << gpLabel(axisLabel(d.input_names[static_cast<std::size_t>(j)], uunit(j))) << "\nset yrange " << r.text() << "\nplot "
        << L << " every ::1 using 1:" << col_uref(j) << " with lines dt 2 lw 2 lc rgb 'black' notitle, " << L
        << " every ::1 using 1:" << col_u(j) << " with lines lw 1.5 lc rgb '#1f77b4' notitle";
      if (nominal)
        s << ", " << L << " every ::1 using 1:($" << col_uref(j) << "+$" << col_ubar(j)
          << ") with lines lw 1 lc rgb '#ff7f0e' notitle";
      if (U.dim() == m)
        s << ", " << fmt(U.lower[j], "%.9g") << " with lines lc rgb 'red' notitle, " << fmt(U.upper[j], "%.9g")
          << " with lines lc rgb 'red' notitle";
      s << "\n";
    }
    s << "unset multiplot\n";
    run("inputs.png", s.str());
  }
  {  // tube.png: the error Δx in the tube x̄₀ ⊕ Z_x (around the nominal error, not around 0) and ΔX
    std::ostringstream csv;
    csv << "t";
    for (int i = 0; i < n; ++i) csv << ",dx_" << sname(i);
    for (int i = 0; i < n; ++i) csv << ",xbar0_" << sname(i);
    csv << "\n";
    VectorXd e(n);
    std::vector<Range> r(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < K; ++k) {
      core::wrappedError<double>(log.x[k], log.x_ref[k], d.angle_states, e);
      csv << fmt(log.t[k], "%.9g");
      for (int i = 0; i < n; ++i) csv << "," << fmt(e[i], "%.9g"), r[static_cast<std::size_t>(i)].add(e[i]);
      for (int i = 0; i < n; ++i) {
        const double xb = nominal ? log.x_nominal[k][i] : std::numeric_limits<double>::quiet_NaN();
        csv << "," << fmt(xb, "%.9g");
        if (tube) r[static_cast<std::size_t>(i)].add(xb + zlo[i]), r[static_cast<std::size_t>(i)].add(xb + zhi[i]);
      }
      csv << "\n";
    }
    writeText(c.dir + "/tube.csv", csv.str());
    const int cols = 2, rows = (n + 1) / 2;
    std::ostringstream s;
    s << terminal(1100, 260 * rows) << "set output 'tube.png'\n";
    s << "set multiplot layout " << rows << "," << cols << " title "
      << gpLabel(std::string("tracking error dx (blue)") + (tube ? " in the tube xbar_0 + Z_x (orange) around the nominal error xbar_0" : "") +
                 ", " + (certified ? "guaranteed bound dX (red)" : "constraint dX (red; not certified)"))
      << "\n";
    for (int i = 0; i < n; ++i) {
      Range& ri = r[static_cast<std::size_t>(i)];
      if (have_bound) ri.add(-bound[i]), ri.add(bound[i]);
      const int ce = 2 + i, cb = 2 + n + i;
      s << "set title " << gpLabel("error " + sname(i)) << "\nset xlabel 't [s]'\n" << trange << "set ylabel "
        << gpLabel(axisLabel("dx " + sname(i), sunit(i))) << "\nset yrange " << ri.text() << "\nplot ";
      if (tube)
        s << "'tube.csv' every ::1 using 1:($" << cb << "+(" << fmt(zlo[i], "%.9g") << ")):($" << cb << "+("
          << fmt(zhi[i], "%.9g") << ")) with filledcurves " << tube_fill << " notitle, 'tube.csv' every ::1 using 1:" << cb
          << " with lines lw 1 lc rgb '#ff7f0e' notitle, ";
      if (have_bound)
        s << fmt(bound[i], "%.9g") << " with lines lc rgb 'red' notitle, " << fmt(-bound[i], "%.9g")
          << " with lines lc rgb 'red' notitle, ";
      s << "'tube.csv' every ::1 using 1:" << ce << " with lines lw 1.5 lc rgb '#1f77b4' notitle\n";
    }
    s << "unset multiplot\n";
    run("tube.png", s.str());
  }
  (void)st;
}

/// First sample at or after time t (phase starts, decision 41's rounding).
long firstSampleOf(double t, double ts) { return static_cast<long>(std::ceil(t / ts - 1e-9)); }

/// DIR/weights.csv: per sample t, phase, blend and the scheduled weights relative to the design's
/// (diagonals: L(k)_ii / L_σ(k),ii, R(k)_jj / R_σ(k),jj; for diagonal weights the factors).
void writeWeights(const PreparedMission& p, const runtime::WeightSchedule& ws, int samples, const std::string& path) {
  const runtime::Scheduler s(p.design, p.reference, "reference.csv", ws);
  std::ostringstream c;
  c << "t,phase,blend";
  for (const auto& nm : p.design.state_names) c << ",L_" << nm;
  for (const auto& nm : p.design.input_names) c << ",R_" << nm;
  c << "\n";
  for (long k = 0; k < samples; ++k) {
    c << fmt(s.time(k), "%.6g") << "," << s.phase(k) << "," << fmt(s.blend(k), "%.6g");
    const MatrixXd& L = s.stateWeight(k);
    const MatrixXd& R = s.inputWeight(k);
    for (Index i = 0; i < L.rows(); ++i) c << "," << fmt(L(i, i) / s.node(k).L(i, i), "%.6g");
    for (Index i = 0; i < R.rows(); ++i) c << "," << fmt(R(i, i) / s.node(k).R(i, i), "%.6g");
    c << "\n";
  }
  writeText(path, c.str());
}

std::string markdownRow(const std::vector<std::string>& cells);

std::string factorText(const std::vector<std::string>& names, const VectorXd& f) {
  std::string t;
  bool some_one = false;
  for (std::size_t i = 0; i < names.size() && static_cast<Index>(i) < f.size(); ++i) {
    if (f[static_cast<Index>(i)] != 1.0)
      t += (t.empty() ? "" : ", ") + names[i] + " " + fmt(f[static_cast<Index>(i)]);
    else
      some_one = true;
  }
  return t.empty() ? "1 (as designed)" : t + (some_one ? " (others 1)" : "");
}

std::string weightPhasesMarkdown(const PreparedMission& p, const runtime::WeightSchedule& ws) {
  std::ostringstream md;
  const double ts = p.design.sample_time;
  md << "## Stage-weight phases\n\n";
  md << "Factors of the design's L_i, R_i (each in (0, 1], so every scheduled weight and every blend "
        "lies below the certified one: docs/decisions.md 41); ramp "
     << fmt(ws.ramp) << " s (smoothstep) into each later phase. The closed-loop cost uses the scheduled weights.\n\n";
  md << markdownRow({"phase", "name", "from [s]", "first sample", "ramp ends [s]", "state factors", "input factors"});
  md << markdownRow({"---", "---", "---", "---", "---", "---", "---"});
  for (std::size_t i = 0; i < ws.phases.size(); ++i) {
    const auto& ph = ws.phases[i];
    md << markdownRow({std::to_string(i), ph.name, fmt(ph.start), std::to_string(firstSampleOf(ph.start, ts)),
                       i == 0 ? "-" : fmt(ph.start + ws.ramp), factorText(p.design.state_names, ph.state_factor),
                       factorText(p.design.input_names, ph.input_factor)});
  }
  md << "\nPer-sample weights: `weights.csv` (diagonals of L(k), R(k) over the design's), plot `weights.png`.\n\n";
  return md.str();
}

/// DIR/weights.png: scheduled weight factors over time (states top, inputs bottom).
void plotWeights(PlotContext& c, const runtime::WeightSchedule& ws, const std::string& csv) {
  const auto& d = c.p->design;
  const int n = static_cast<int>(d.state_names.size());
  const int m = static_cast<int>(d.input_names.size());
  std::ostringstream s;
  s << terminal(1000, 600) << "set output " << gpQuote(c.dir + "/weights.png") << "\n";
  s << "set multiplot layout 2,1 title 'scheduled stage weights over the design''s (phase starts dashed)'\n";
  s << "set yrange [0:1.05]\nset key outside right\nset xlabel 't [s]'\nset ylabel 'factor'\n";
  for (std::size_t i = 1; i < ws.phases.size(); ++i)
    s << "set arrow from " << ws.phases[i].start << ", graph 0 to " << ws.phases[i].start
      << ", graph 1 nohead dt 2 lc rgb 'gray'\n";
  const std::string L = gpQuote(csv);
  s << "set title 'state weights L(k)_{ii} / L_{ii}'\nplot ";
  for (int i = 0; i < n; ++i)
    s << (i ? ", " : "") << L << " every ::1 using 1:" << 4 + i << " with lines lw 2 title '"
      << d.state_names[static_cast<std::size_t>(i)] << "'";
  s << "\nset title 'input weights R(k)_{jj} / R_{jj}'\nplot ";
  for (int i = 0; i < m; ++i)
    s << (i ? ", " : "") << L << " every ::1 using 1:" << 4 + n + i << " with lines lw 2 title '"
      << d.input_names[static_cast<std::size_t>(i)] << "'";
  s << "\nunset multiplot\n";
  std::string why;
  if (!runGnuplot(s.str(), &why)) c.errors.push_back("weights.png: " + why);
}

/// Preparation of the mission and Monte-Carlo commands: reuse DIR/design.json, write outputs there.
PrepareOptions prepareOptions(const std::string& mission, const std::string& design, const std::string& out_dir,
                              bool no_sets, const std::string& out_name) {
  PrepareOptions po;
  po.mission_path = mission;
  po.design_path = design;
  po.cache_dir = out_dir;
  po.cache_name = out_name;
  po.no_sets = no_sets;
  return po;
}

std::string markdownRow(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const auto& c : cells) s += " " + c + " |";
  return s + "\n";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// tubewalk mission

int runMissionCommand(const MissionCommandOptions& o, std::ostream& out, std::ostream& err) {
  core::OutputDirectory od(o.out_dir);  // written atomically, one writer at a time (decision 91)
  const std::string dir = od.path();
  const int total_stages = 5;
  int stage = 0;
  auto progress = [&](const std::string& s) {
    // Appended piece by piece: GCC 12's -Wrestrict false positive on "[" + std::string&& (PR 105329).
    std::string line = "[";
    line += std::to_string(std::min(stage, total_stages));
    line += "/";
    line += std::to_string(total_stages);
    line += "] ";
    line += s;
    if (o.progress)
      o.progress(line);
    else if (!o.quiet)
      err << line << "\n";
  };
  PreparedMission p;
  PrepareOptions po = prepareOptions(o.mission_path, o.design_path, dir, o.no_sets, o.out_dir);
  po.progress = [&](const std::string& s) {
    if (s.rfind("design", 0) == 0) stage = 1;
    if (s.rfind("plan", 0) == 0) stage = 2;
    progress(s);
  };
  std::string why;
  const int rc = prepareMission(po, p, &why);
  if (!p.design_summary.empty() && !o.quiet) out << p.design_summary << "\n";
  if (rc != 0) {
    err << "mission " << o.mission_path << ": " << why << "\n";
    json sj;
    sj["certified"] = p.design.certified();
    sj["weakest_link"] = p.design.certification.weakest;
    sj["status"] = why;
    writeText(dir + "/summary.json", sj.dump(2) + "\n");
    od.commit();
    return rc;
  }

  stage = 3;
  FlightConfig fc;
  fc.disturbance = missionMode(p.mission.disturbance.mode);
  fc.disturbance_scale = p.mission.disturbance.mode == "none" ? 0.0 : p.mission.disturbance.scale;
  fc.seed = o.seed != 0 ? o.seed : p.mission.disturbance.seed;
  fc.extra_samples = o.extra_samples;
  progress("simulate: " + std::to_string(p.reference.size() + fc.extra_samples) + " samples, disturbance " +
           p.mission.disturbance.mode + " x" + fmt(fc.disturbance_scale) + " (seed " + std::to_string(fc.seed) + ")");
  runtime::SimulationLog log;
  const FlightStats st = fly(p, p.design, fc, &log);
  const std::string log_csv = dir + "/log.csv";
  runtime::writeLog(log, log_csv);
  const runtime::WeightSchedule schedule = weightSchedule(p.mission);
  if (!schedule.empty()) writeWeights(p, schedule, log.size(), dir + "/weights.csv");

  stage = 4;
  progress("report: summary.json, report.md");
  const auto& names = p.design.state_names;
  const VectorXd bound = stateErrorBound(p);
  const VectorXd rpi = rpiHalfWidths(p.design);
  const int usable = st.optimal + st.suboptimal;
  const bool inside = bound.size() == st.max_abs_error.size() && (st.max_abs_error.array() <= bound.array() + 1e-9).all();
  // Certified: every link of the design's certification report proved (decision 51); a flight
  // without sets is not.
  const bool certified = p.design.feasible && p.design.sets.computed && p.design.sets.certified && p.design.certified();
  json sj;
  sj["mission"] = o.mission_path;
  sj["problem"] = p.mission.problem_file;
  sj["certified"] = certified;
  sj["weakest_link"] = p.design.certification.weakest;
  {
    json links = json::array();
    for (const auto& l : p.design.certification.links)
      links.push_back({{"name", l.name}, {"method", l.method}, {"holds", l.holds}, {"margin", l.margin}});
    sj["certification"] = links;
  }
  sj["design"] = {{"origin", p.design_origin},
                  {"worst_margin", p.design.certificate.worst_margin},
                  {"objective", p.design.objective},
                  {"sets_certified", p.design.sets.certified},
                  {"seconds", p.design_seconds}};
  sj["plan"] = {{"samples", p.reference.size()},
                {"duration", p.reference.t.back() - p.reference.t.front()},
                {"seconds", p.plan_seconds}};
  {  // The peak speed in the workspace plane and D: what the flight demanded of the design (the
     // walk and the dwell per node: walkJson below).
    const int px = p.mission.position_x, pz = p.mission.position_z;
    double peak = 0.0;
    for (std::size_t k = 1; k < p.reference.x.size(); ++k) {
      const double dt = p.reference.t[k] - p.reference.t[k - 1];
      if (dt > 0.0) peak = std::max(peak, std::hypot(p.reference.x[k][px] - p.reference.x[k - 1][px],
                                                     p.reference.x[k][pz] - p.reference.x[k - 1][pz]) / dt);
    }
    sj["peak_speed"] = peak;
    const core::Box& D = p.mission.problem.bounds.disturbance;
    if (D.dim() == static_cast<Index>(names.size())) sj["disturbance_half_width"] = namedVector(names, 0.5 * D.width());
  }
  sj["samples"] = st.samples;
  walkJson(p.reference.node, sj);  // the walk the loop schedules (held at its last node beyond the end)
  sj["max_abs_error"] = namedVector(names, st.max_abs_error);
  sj["final_abs_error"] = namedVector(names, st.final_error.cwiseAbs());
  sj["tube_bound"] = namedVector(names, bound);
  if (rpi.size() > 0) sj["rpi_half_width"] = namedVector(names, rpi);
  sj["max_abs_tube_error"] = namedVector(names, st.max_abs_rpi_error);
  sj["errors_inside_bounds"] = inside;
  sj["constraint_violations"] = st.state_violations + st.input_violations;
  sj["state_constraint_violations"] = st.state_violations;
  sj["input_constraint_violations"] = st.input_violations;
  sj["tube_exits"] = st.tube_exits;
  sj["cost"] = st.cost;
  sj["qp"] = {{"usable_fraction", st.samples ? static_cast<double>(usable) / st.samples : 0.0},
              {"optimal", st.optimal},
              {"suboptimal", st.suboptimal},
              {"fallback", st.fallback},
              {"invalid_measurement", st.invalid},
              {"iterations_max", st.iterations_max},
              {"nominal_start_moved_samples", st.nominal_moved},
              {"max_abs_nominal_start", namedVector(names, st.max_abs_nominal_start)},
              {"solve_us_median", median(st.solve_us)},
              {"solve_us_max", st.solve_us.empty() ? 0.0 : *std::max_element(st.solve_us.begin(), st.solve_us.end())}};
  if (!schedule.empty()) {
    json phases = json::array();
    for (const auto& ph : schedule.phases)
      phases.push_back({{"name", ph.name},
                        {"from", ph.start},
                        {"first_sample", firstSampleOf(ph.start, p.design.sample_time)},
                        {"state_factor", namedVector(names, ph.state_factor)},
                        {"input_factor", namedVector(p.design.input_names, ph.input_factor)}});
    sj["stage_weights"] = {{"ramp", schedule.ramp}, {"phases", phases}};
  }
  if (st.online) sj["replanning"] = json::parse(replanningJson(st));
  writeText(dir + "/summary.json", sj.dump(2) + "\n");

  std::ostringstream md;
  md << "# Mission report: " << (p.mission.name.empty() ? o.mission_path : p.mission.name) << "\n\n";
  md << "Mission `" << o.mission_path << "`, problem `" << p.mission.problem_file << "` (hash " << p.mission.problem.hash
     << ").\n\n";
  md << "## Design\n\n";
  md << "- certified: **" << (certified ? "yes" : "no") << "**"
     << (certified ? std::string() : " (weakest link: " + p.design.certification.weakest + ")") << " ("
     << p.design_origin << "), worst LMI margin "
     << fmt(p.design.certificate.worst_margin) << " at node " << p.design.certificate.node << " → "
     << p.design.certificate.successor << ", vertex " << p.design.certificate.vertex << "\n";
  md << "- nodes: " << p.design.nodes.size() << ", solver " << p.design.solver.name << " (" << p.design.solver.status
     << ", " << p.design.solver.iterations << " iterations)\n";
  md << "- tube sets: " << (p.design.sets.computed ? (p.design.sets.certified ? "certified" : "not certified") : "not computed")
     << ", Z_x " << p.design.sets.rpi.rows() << " rows\n\n";
  md << "## Reference\n\n- " << p.reference.size() << " samples, " << fmt(p.reference.t.back() - p.reference.t.front(), "%.2f")
     << " s; walk:";
  {
    const auto runs = walkRuns(p.reference.node);
    for (const auto& r : runs) md << " " << r.node << " (" << r.samples << (r.samples == 1 ? " sample)" : " samples)");
    const WalkCounts wc = walkCounts(runs);
    md << " (" << wc.nodes << " nodes, " << runs.size() << " visits, the shortest " << wc.shortest << " samples)";
  }
  md << "\n\n## Tracking\n\n";
  md << markdownRow({"state", "max abs error", "final abs error", certified ? "guaranteed bound ΔX" : "constraint ΔX (not guaranteed)", "RPI half-width Z_x",
                     "max abs tube error", "inside"});
  md << markdownRow({"---", "---", "---", "---", "---", "---", "---"});
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Index ii = static_cast<Index>(i);
    md << markdownRow({names[i], fmt(st.max_abs_error[ii]), fmt(std::abs(st.final_error[ii])),
                       bound.size() > ii ? fmt(bound[ii]) : "-", rpi.size() > ii ? fmt(rpi[ii]) : "-",
                       fmt(st.max_abs_rpi_error[ii]),
                       bound.size() > ii && st.max_abs_error[ii] <= bound[ii] + 1e-9 ? "yes" : "NO"});
  }
  md << "\n## Constraints and QP\n\n";
  md << "- samples: " << st.samples << "; state constraint violations: " << st.state_violations
     << "; input saturations (commands outside U): " << st.input_violations << "; tube exits: " << st.tube_exits << "\n";
  md << "- QP: " << st.optimal << " optimal, " << st.suboptimal << " suboptimal, " << st.fallback << " fallback, "
     << st.invalid << " invalid; iterations max " << st.iterations_max << "; solve time median "
     << fmt(median(st.solve_us), "%.1f") << " µs\n";
  md << "- closed-loop cost Σ ΔxᵀLΔx + ΔuᵀRΔu: " << fmt(st.cost) << "\n\n";
  if (!schedule.empty()) md << weightPhasesMarkdown(p, schedule);
  md << "## Plots\n\n![trajectory](trajectory.png)\n\n![cells](cells.png)\n\n![states](states.png)\n\n![inputs](inputs.png)\n\n![tube](tube.png)\n";
  if (!schedule.empty()) md << "\n![weights](weights.png)\n";

  std::vector<std::string> plot_errors;
  if (o.plots) {
    stage = 5;
    progress("plots: trajectory.png, cells.png, states.png, inputs.png, tube.png");
    PlotContext pc{&p, dir, log_csv, {}};
    plotAll(pc, st, log, certified);
    if (!schedule.empty()) plotWeights(pc, schedule, dir + "/weights.csv");
    plot_errors = pc.errors;
    for (const auto& e : plot_errors) err << "warning: plot " << e << "\n";
  }
  writeText(dir + "/report.md", md.str());
  od.commit();

  if (!o.quiet) {
    out << "mission " << (p.mission.name.empty() ? o.mission_path : p.mission.name) << ": certified "
        << (certified ? "yes" : (p.design.sets.computed ? "no (weakest link: " + p.design.certification.weakest + ")"
                                                         : std::string("no (no tube sets: untightened constraints)")))
        << ", " << st.samples << " samples, violations " << st.state_violations << " state / "
        << st.input_violations << " input, tube exits " << st.tube_exits << ", QP usable " << usable << "/" << st.samples
        << ", iterations max " << st.iterations_max << ", median " << fmt(median(st.solve_us), "%.1f") << " us\n";
    {
      const auto runs = walkRuns(p.reference.node);
      out << "  walk:";
      for (const auto& r : runs) out << " " << r.node;
      const WalkCounts wc = walkCounts(runs);
      out << " (" << wc.nodes << " nodes, shortest visit " << wc.shortest << " samples)\n";
    }
    out << "  state      max|err|   bound\n";
    for (std::size_t i = 0; i < names.size(); ++i)
      out << "  " << std::left << std::setw(10) << names[i] << " " << std::setw(10)
          << fmt(st.max_abs_error[static_cast<Index>(i)]) << " "
          << (bound.size() > static_cast<Index>(i) ? fmt(bound[static_cast<Index>(i)]) : "-") << "\n";
    if (st.online) {
      out << "  replanning (loop at T_s x " << fmt(p.mission.replan.time_scale) << " wall): missed loop deadlines "
          << st.missed_deadlines << ", max step " << fmt(1e3 * st.max_step_seconds, "%.2f") << " ms, offers refused "
          << st.offers_refused << "\n";
      for (const auto& r : st.replans) {
        out << "    goal (" << fmt(r.event.x) << ", " << fmt(r.event.z) << ") at " << fmt(r.event.at) << " s: ";
        if (r.superseded) {
          out << "superseded\n";
        } else if (r.adopted) {
          out << "adopted at sample " << r.answer_sample << " (delay " << fmt(r.delay_seconds, "%.2f")
              << " s), spliced at sample " << r.splice_sample << " (delay " << fmt(r.splice_delay_seconds, "%.2f")
              << " s), attempts " << r.attempts << "\n";
        } else {
          out << "not adopted, attempts " << r.attempts << ": " << r.message << "\n";
        }
      }
    }
    out << "outputs in " << o.out_dir << ": design.json reference.csv log.csv report.md summary.json"
        << (schedule.empty() ? "" : " weights.csv")
        << (o.plots ? " trajectory.png cells.png states.png inputs.png tube.png" : "")
        << (o.plots && !schedule.empty() ? " weights.png" : "") << "\n";
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Monte-Carlo

MonteCarloStats monteCarlo(const PreparedMission& p, const core::DesignArtifact& design, int runs, std::uint64_t seed,
                           int extra_samples, int threads, std::vector<FlightStats>* per_run,
                           const std::function<void(int, int)>& progress) {
  std::vector<FlightStats> all(static_cast<std::size_t>(runs));
  std::vector<VectorXd> init(static_cast<std::size_t>(runs));
  for (int r = 0; r < runs; ++r) init[static_cast<std::size_t>(r)] = sampleAdmissibleError(p, seed + 7919ULL * static_cast<std::uint64_t>(r));
  std::atomic<int> done{0};
  std::unique_ptr<tbb::global_control> gc;
  if (threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  const double scale = p.mission.disturbance.mode == "none" ? 0.0 : p.mission.disturbance.scale;
  tbb::parallel_for(0, runs, [&](int r) {
    FlightConfig fc;
    fc.initial_error = init[static_cast<std::size_t>(r)];
    fc.disturbance = (r % 2 == 0) ? runtime::DisturbanceMode::kUniform : runtime::DisturbanceMode::kVertex;
    fc.disturbance_scale = scale > 0.0 ? scale : 1.0;
    fc.seed = seed + static_cast<std::uint64_t>(r);
    fc.extra_samples = extra_samples;
    all[static_cast<std::size_t>(r)] = fly(p, design, fc);
    const int d = ++done;
    if (progress) progress(d, runs);
  });
  MonteCarloStats s;
  s.runs = runs;
  const Index n = static_cast<Index>(design.state_names.size());
  s.max_abs_error = VectorXd::Zero(n);
  s.mean_max_abs_error = VectorXd::Zero(n);
  s.max_abs_nominal_start = VectorXd::Zero(n);
  const VectorXd bound = stateErrorBound(p);
  std::vector<double> solve;
  for (const auto& f : all) {
    s.runs_with_state_violation += f.state_violations > 0;
    s.runs_with_input_violation += f.input_violations > 0;
    s.runs_with_tube_exit += f.tube_exits > 0;
    s.runs_with_fallback += f.fallback > 0;
    s.state_violations += f.state_violations;
    s.input_violations += f.input_violations;
    s.tube_exits += f.tube_exits;
    s.fallback += f.fallback;
    s.unusable += f.unusable();
    s.samples += f.samples;
    s.max_abs_error = s.max_abs_error.cwiseMax(f.max_abs_error);
    s.mean_max_abs_error += f.max_abs_error / std::max(1, runs);
    s.mean_cost += f.cost / std::max(1, runs);
    s.iterations_max = std::max(s.iterations_max, f.iterations_max);
    s.nominal_moved += f.nominal_moved;
    s.runs_with_nominal_moved += f.nominal_moved > 0;
    if (f.max_abs_nominal_start.size() == n) s.max_abs_nominal_start = s.max_abs_nominal_start.cwiseMax(f.max_abs_nominal_start);
    if (bound.size() == n) {
      const double ratio = (f.final_error.cwiseAbs().array() / bound.array()).maxCoeff();
      s.max_final_error_ratio = std::max(s.max_final_error_ratio, ratio);
      s.converged += ratio <= 0.05;
    }
    solve.insert(solve.end(), f.solve_us.begin(), f.solve_us.end());
    if (f.online) {
      s.online = true;
      s.missed_deadlines += f.missed_deadlines;
      s.max_step_seconds = std::max(s.max_step_seconds, f.max_step_seconds);
      s.offers_refused += f.offers_refused;
      for (const auto& r : f.replans) {
        ++s.goal_events;
        if (r.superseded) ++s.superseded;
        else if (r.adopted) ++s.adopted;
        else ++s.not_adopted;
        if (r.adopted) {
          s.delays.push_back(r.delay_seconds);
          s.splice_delays.push_back(r.splice_delay_seconds);
        }
        s.retries += std::max(0, r.attempts - 1);
        s.solve_seconds.insert(s.solve_seconds.end(), r.solve_seconds.begin(), r.solve_seconds.end());
      }
    }
  }
  s.solve_us_median = median(solve);
  if (per_run) *per_run = std::move(all);
  return s;
}

int runMonteCarloCommand(const MonteCarloOptions& o, std::ostream& out, std::ostream& err) {
  if (o.runs < 1) throw InputError("--runs", std::to_string(o.runs), "must be >= 1");
  core::OutputDirectory od(o.out_dir);  // written atomically, one writer at a time (decision 91)
  const std::string dir = od.path();
  PreparedMission p;
  PrepareOptions po = prepareOptions(o.mission_path, o.design_path, dir, o.no_sets, o.out_dir);
  po.progress = [&](const std::string& s) {
    if (o.progress)
      o.progress(s);
    else if (!o.quiet)
      err << s << "\n";
  };
  std::string why;
  const int rc = prepareMission(po, p, &why);
  if (rc != 0) {
    err << "montecarlo " << o.mission_path << ": " << why << "\n";
    od.commit();
    return rc;
  }
  ProgressBar bar(!o.quiet && !o.progress);
  std::vector<FlightStats> per;
  const auto t0 = std::chrono::steady_clock::now();
  const MonteCarloStats s = monteCarlo(p, p.design, o.runs, o.seed, o.extra_samples, o.threads, &per, [&](int d, int t) {
    if (o.progress)
      o.progress("flights " + std::to_string(d) + "/" + std::to_string(t));
    else
      bar.update(d, t, "flights");
  });
  const double flight_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bar.finish();
  const auto& names = p.design.state_names;
  const VectorXd bound = stateErrorBound(p);
  // Per-run CSV.
  {
    std::ostringstream csv;
    csv << "run,disturbance,samples,state_violations,input_violations,tube_exits,fallback,unusable,iterations_max,cost";
    for (const auto& nm : names) csv << ",max_abs_error_" << nm;
    csv << "\n";
    for (std::size_t r = 0; r < per.size(); ++r) {
      const FlightStats& f = per[r];
      csv << r << "," << (r % 2 == 0 ? "uniform" : "vertex") << "," << f.samples << "," << f.state_violations << ","
          << f.input_violations << "," << f.tube_exits << "," << f.fallback << "," << f.unusable() << "," << f.iterations_max
          << "," << fmt(f.cost, "%.8g");
      for (Index i = 0; i < f.max_abs_error.size(); ++i) csv << "," << fmt(f.max_abs_error[i], "%.8g");
      csv << "\n";
    }
    writeText(dir + "/montecarlo.csv", csv.str());
  }
  std::ostringstream md;
  md << "# Monte-Carlo: " << o.mission_path << "\n\n";
  if (p.design.sets.rpi.rows() == 0)
    md << "**Without tube sets" << (o.no_sets ? " (`--no-sets`)" : "")
       << ": not certified.** Untightened ΔX and U, x̄_0 = Δx, no terminal set; tube exits are not measured.\n\n";
  md << o.runs << " flights, seed " << o.seed << " (run r: initial error seed " << o.seed << " + 7919 r, disturbance seed "
     << o.seed << " + r), random initial errors "
     << (p.design.sets.rpi.rows() == 0 ? "uniform in 10 % of ΔX" : "in Z_x ⊕ (X_f ∩ ΔX₋)")
     << ", disturbances uniform in D (even runs) and switching between vertices of D (odd runs), "
     << o.extra_samples << " samples of hover after the reference.\n\n";
  md << markdownRow({"quantity", "runs affected", "samples"}) << markdownRow({"---", "---", "---"});
  md << markdownRow({"state constraint violations", std::to_string(s.runs_with_state_violation), std::to_string(s.state_violations)});
  md << markdownRow({"input saturations (command outside U)", std::to_string(s.runs_with_input_violation), std::to_string(s.input_violations)});
  md << markdownRow({"tube exits (Δx − x̄₀ ∉ Z_x)", std::to_string(s.runs_with_tube_exit), std::to_string(s.tube_exits)});
  md << markdownRow({"fallback uses (QP not usable)", std::to_string(s.runs_with_fallback), std::to_string(s.fallback)});
  md << "\nTotal samples " << s.samples << ", unusable QPs " << s.unusable << ", QP iterations max " << s.iterations_max
     << ", median solve " << fmt(s.solve_us_median, "%.1f") << " µs, converged runs " << s.converged << "/" << s.runs
     << ", mean closed-loop cost " << fmt(s.mean_cost) << ".\n\n";
  md << "The QP acting: x̄*₀ ≠ 0 (the nominal start moved off the measured error) in " << s.nominal_moved
     << " samples of " << s.runs_with_nominal_moved << " runs.\n\n";
  md << markdownRow({"state", "max abs error (all runs)", "mean of per-run max", "bound ΔX", "max abs x̄*₀"})
     << markdownRow({"---", "---", "---", "---", "---"});
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Index ii = static_cast<Index>(i);
    md << markdownRow({names[i], fmt(s.max_abs_error[ii]), fmt(s.mean_max_abs_error[ii]),
                       bound.size() > ii ? fmt(bound[ii]) : "-",
                       s.max_abs_nominal_start.size() > ii ? fmt(s.max_abs_nominal_start[ii]) : "-"});
  }
  md << "\n![errors](montecarlo.png)\n";
  writeText(dir + "/montecarlo.md", md.str());
  json j;
  j["runs"] = s.runs;
  j["seed"] = o.seed;
  j["state_constraint_violations"] = s.state_violations;
  j["input_constraint_violations"] = s.input_violations;
  j["tube_exits"] = s.tube_exits;
  j["fallback"] = s.fallback;
  j["unusable_qps"] = s.unusable;
  j["samples"] = s.samples;
  j["converged"] = s.converged;
  j["max_abs_error"] = namedVector(names, s.max_abs_error);
  j["tube_bound"] = namedVector(names, bound);
  j["qp"] = {{"iterations_max", s.iterations_max},
             {"solve_us_median", s.solve_us_median},
             {"nominal_start_moved_samples", s.nominal_moved},
             {"nominal_start_moved_runs", s.runs_with_nominal_moved},
             {"max_abs_nominal_start", namedVector(names, s.max_abs_nominal_start)}};
  j["flight_seconds"] = flight_seconds;
  if (s.online) {
    const auto mx = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
    j["replanning"] = {{"goal_events", s.goal_events},
                       {"adopted", s.adopted},
                       {"not_adopted", s.not_adopted},
                       {"superseded", s.superseded},
                       {"offers_refused", s.offers_refused},
                       {"retries", s.retries},
                       {"missed_loop_deadlines", s.missed_deadlines},
                       {"max_step_ms", 1e3 * s.max_step_seconds},
                       {"adoption_delay_s", {{"median", median(s.delays)}, {"max", mx(s.delays)}}},
                       {"splice_delay_s", {{"median", median(s.splice_delays)}, {"max", mx(s.splice_delays)}}},
                       {"solve_wall_s", {{"median", median(s.solve_seconds)}, {"max", mx(s.solve_seconds)}}},
                       {"time_scale", p.mission.replan.time_scale}};
    std::vector<json> runs_j;
    for (const auto& f : per) runs_j.push_back(json::parse(replanningJson(f)));
    j["replanning_runs"] = runs_j;
  }
  writeText(dir + "/montecarlo.json", j.dump(2) + "\n");
  if (o.plots && bound.size() > 0) {
    // Per-run max |error| normalised by the bound, per state: every point must stay below 1.
    std::ostringstream s2;
    s2 << terminal(1000, 450) << "set output " << gpQuote(dir + "/montecarlo.png") << "\n";
    const bool certified = p.design.feasible && p.design.sets.computed && p.design.sets.certified && p.design.certified();
    s2 << (certified ? "set title 'per-run max |error| / guaranteed bound {/Symbol D}X (must stay below 1)'\n"
                     : "set title 'per-run max |error| / constraint {/Symbol D}X (not certified: no guarantee)'\n")
       << "set xlabel 'run'\nset ylabel 'ratio'\n"
       << "set key outside right\nset yrange [0:1.1]\n";
    s2 << "plot 1 with lines lc rgb 'red' lw 2 title 'bound'";
    const int first_col = 11;
    for (std::size_t i = 0; i < names.size(); ++i)
      s2 << ", " << gpQuote(dir + "/montecarlo.csv") << " every ::1 using 1:($" << first_col + static_cast<int>(i)
         << "/" << bound[static_cast<Index>(i)] << ") with points pt 7 ps 0.4 title '" << names[i] << "'";
    s2 << "\n";
    std::string e;
    const std::string script = "set datafile separator ','\n" + s2.str();
    if (!runGnuplot(script, &e)) err << "warning: plot montecarlo.png: " << e << "\n";
  }
  od.commit();
  out << "montecarlo " << o.mission_path << ": " << s.runs << " runs, " << s.samples << " samples, flights "
      << fmt(flight_seconds, "%.2f") << " s wall\n";
  out << "  state constraint violations " << s.state_violations << " (runs " << s.runs_with_state_violation << ")\n";
  out << "  input constraint violations " << s.input_violations << " (runs " << s.runs_with_input_violation << ")\n";
  out << "  tube exits " << s.tube_exits << " (runs " << s.runs_with_tube_exit << ")\n";
  out << "  fallback uses " << s.fallback << ", unusable QPs " << s.unusable << "\n";
  out << "  converged " << s.converged << "/" << s.runs << ", QP iterations max " << s.iterations_max << ", median solve "
      << fmt(s.solve_us_median, "%.1f") << " us\n";
  out << "  QP acting (nominal start x̄0 != 0): " << s.nominal_moved << " samples in " << s.runs_with_nominal_moved
      << " runs, max |x̄0|∞ " << fmt(s.max_abs_nominal_start.size() ? s.max_abs_nominal_start.maxCoeff() : 0.0) << "\n";
  if (s.online) {
    const auto mx = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
    out << "  replanning: " << s.goal_events << " goal events, " << s.adopted << " adopted, " << s.not_adopted
        << " not adopted, " << s.superseded << " superseded, " << s.offers_refused << " offers refused (" << s.retries
        << " retries); missed loop deadlines " << s.missed_deadlines << ", max step " << fmt(1e3 * s.max_step_seconds, "%.2f")
        << " ms\n  adoption delay median " << fmt(median(s.delays), "%.2f") << " s, max " << fmt(mx(s.delays), "%.2f")
        << " s; splice delay median " << fmt(median(s.splice_delays), "%.2f") << " s; solve median "
        << fmt(median(s.solve_seconds), "%.3f") << " s, max " << fmt(mx(s.solve_seconds), "%.3f") << " s wall\n";
  }
  out << "  max |error|:";
  for (std::size_t i = 0; i < names.size(); ++i) out << " " << names[i] << " " << fmt(s.max_abs_error[static_cast<Index>(i)]);
  out << "\noutputs in " << o.out_dir << ": montecarlo.csv montecarlo.md montecarlo.json" << (o.plots ? " montecarlo.png" : "")
      << "\n";
  return 0;
}

}  // namespace tubewalk::missions
