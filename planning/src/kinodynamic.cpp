// OMPL control-based planning (SST / RRT) with the model's RK4 map as propagator.
#include "tubewalk/planning/kinodynamic.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace tubewalk::planning {
namespace {

/// OMPL 1.5's SST deletes its witnesses in freeMemory() without freeing the state and the control
/// that each one allocated in Motion's constructor (Motion has no destructor of its own):
/// LeakSanitizer reported one state and one control per witness of every plan (decision 118).
/// This destructor frees them first; SST's destructor then deletes the witness objects as before.
class Sst final : public oc::SST {
 public:
  using oc::SST::SST;
  Sst(const Sst&) = delete;
  Sst& operator=(const Sst&) = delete;
  Sst(Sst&&) = delete;
  Sst& operator=(Sst&&) = delete;
  ~Sst() override {
    if (!witnesses_) return;
    std::vector<Motion*> witnesses;
    witnesses_->list(witnesses);
    for (Motion* w : witnesses) {
      if (w->state_ != nullptr) si_->freeState(w->state_);
      if (w->control_ != nullptr) siC_->freeControl(w->control_);
      w->state_ = nullptr;
      w->control_ = nullptr;
    }
  }
};

std::mutex& omplMutex() {
  static std::mutex m;
  return m;
}

/// Weighted Euclidean metric on R^n: d(a, b)² = Σ w_i (a_i − b_i)².
class WeightedSpace final : public ob::RealVectorStateSpace {
 public:
  WeightedSpace(unsigned dim, VectorXd w) : ob::RealVectorStateSpace(dim), w_(std::move(w)) {}
  double distance(const ob::State* a, const ob::State* b) const override {
    const auto* va = a->as<StateType>()->values;
    const auto* vb = b->as<StateType>()->values;
    double s = 0.0;
    for (unsigned i = 0; i < getDimension(); ++i) {
      const double d = va[i] - vb[i];
      s += w_[static_cast<Index>(i)] * d * d;
    }
    return std::sqrt(s);
  }

 private:
  VectorXd w_;
};

VectorXd toEigen(const ob::State* s, int n) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return Eigen::Map<const VectorXd>(v, n);
}

double goalDistance(const KinoProblem& p, const VectorXd& x) {
  double d = 0.0;
  for (Index i = 0; i < x.size(); ++i)
    if (std::isfinite(p.goal_tolerance[i])) d = std::max(d, std::abs(x[i] - p.x_goal[i]) / p.goal_tolerance[i]);
  return d;
}

/// Goal box |x_i − g_i| ≤ tol_i; distanceGoal = max_i |x_i − g_i|/tol_i − 1 (≤ 0 inside).
class GoalBox final : public ob::GoalSampleableRegion {
 public:
  GoalBox(const ob::SpaceInformationPtr& si, const KinoProblem& p, core::Box box)
      : ob::GoalSampleableRegion(si), p_(p), box_(std::move(box)) {
    setThreshold(0.0);
  }
  double distanceGoal(const ob::State* st) const override {
    return goalDistance(p_, toEigen(st, p_.model->stateDim())) - 1.0;
  }
  void sampleGoal(ob::State* st) const override {
    auto* v = st->as<ob::RealVectorStateSpace::StateType>()->values;
    for (Index i = 0; i < box_.dim(); ++i) v[i] = rng_.uniformReal(box_.lower[i], box_.upper[i]);
  }
  unsigned maxSampleCount() const override { return std::numeric_limits<unsigned>::max(); }
  bool isSatisfied(const ob::State* st, double* distance) const override {
    const bool ok = ob::GoalRegion::isSatisfied(st, distance);
    if (ok) reached_ = true;
    return ok;
  }
  using ob::GoalRegion::isSatisfied;
  /// A state of the tree reached the goal (SST adds its solution only when it stops).
  [[nodiscard]] bool reached() const { return reached_; }

 private:
  mutable bool reached_ = false;
  const KinoProblem& p_;
  core::Box box_;
  mutable ompl::RNG rng_;
};

class CaptureHandler final : public ompl::msg::OutputHandler {
 public:
  explicit CaptureHandler(std::ostringstream& out) : out_(out) {}
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    static const char* names[] = {"dev2", "dev1", "debug", "info", "warn", "error", "none"};
    out_ << "[ompl " << names[std::clamp(static_cast<int>(level), 0, 6)] << "] " << text << "\n";
  }

 private:
  std::ostringstream& out_;
};

void seedOnce(unsigned seed) {
  static bool seeded = false;
  if (!seeded) {
    ompl::RNG::setSeed(seed);
    seeded = true;
  }
}

core::Box samplingBox(const KinoProblem& p) {
  if (p.sampling_bounds.dim() == p.x_start.size()) return p.sampling_bounds;
  core::Box b = p.state_bounds;
  for (Index i = 0; i < b.dim(); ++i) {
    const double lo = std::min(p.x_start[i], p.x_goal[i]) - 1.0, up = std::max(p.x_start[i], p.x_goal[i]) + 1.0;
    if (!std::isfinite(b.lower[i])) b.lower[i] = lo;
    if (!std::isfinite(b.upper[i])) b.upper[i] = up;
  }
  return b;
}

}  // namespace

std::string toString(KinoPlanner p) { return p == KinoPlanner::kSst ? "sst" : "rrt"; }

KinoPlanner parseKinoPlanner(const std::string& s) {
  if (s == "sst") return KinoPlanner::kSst;
  if (s == "rrt") return KinoPlanner::kRrt;
  throw InputError("planner.type", s, "must be one of sst, rrt, none");
}

std::string toString(KinoStatus s) {
  switch (s) {
    case KinoStatus::kExact:
      return "exact";
    case KinoStatus::kApproximate:
      return "approximate";
    case KinoStatus::kTimeout:
      return "timeout";
    case KinoStatus::kInvalidStart:
      return "invalid_start";
    case KinoStatus::kInvalidGoal:
      return "invalid_goal";
  }
  return "timeout";
}

void KinoProblem::validate() const {
  if (!model) throw InputError("model", "null", "a model is required");
  const int n = model->stateDim(), m = model->inputDim();
  auto need = [](bool ok, const std::string& field, const std::string& value, const std::string& rule) {
    if (!ok) throw InputError(field, value, rule);
  };
  need(sample_time > 0.0, "sample_time", std::to_string(sample_time), "must be > 0");
  need(substeps >= 1, "substeps", std::to_string(substeps), "must be >= 1");
  need(x_start.size() == n && x_goal.size() == n, "start/goal", "", "must have " + std::to_string(n) + " entries");
  need(goal_tolerance.size() == n && (goal_tolerance.array() > 0).all(), "planner.goal_tolerance", "",
       "must have " + std::to_string(n) + " entries > 0");
  need(u_goal.size() == m, "goal input", "", "must have " + std::to_string(m) + " entries");
  need(state_bounds.dim() == n, "state_bounds", std::to_string(state_bounds.dim()), "must have dimension " + std::to_string(n));
  need(input_bounds.dim() == m && input_bounds.lower.allFinite() && input_bounds.upper.allFinite() &&
           (input_bounds.upper.array() > input_bounds.lower.array()).all(),
       "planner.input_bounds", "", "must be a finite box with lower < upper in every input");
  need(distance_weight.size() == 0 || distance_weight.size() == n, "planner.distance_weight", "",
       "must be empty or have " + std::to_string(n) + " entries");
  need(position_x >= 0 && position_x < n && position_z >= 0 && position_z < n, "position", "", "must be state indices");
}

void KinoOptions::validate() const {
  if (iterations < 1) throw InputError("planner.iterations", std::to_string(iterations), "must be >= 1");
  if (!(seconds > 0.0)) throw InputError("planner.seconds", std::to_string(seconds), "must be > 0");
  if (min_steps < 1 || max_steps < min_steps)
    throw InputError("planner.steps", std::to_string(min_steps) + ".." + std::to_string(max_steps),
                     "must satisfy 1 <= min <= max");
  if (goal_bias < 0.0 || goal_bias > 1.0) throw InputError("planner.goal_bias", std::to_string(goal_bias), "must be in [0, 1]");
  if (!(selection_radius > 0.0) || !(pruning_radius > 0.0))
    throw InputError("planner.radius", std::to_string(selection_radius), "SST radii must be > 0");
}

bool isValidState(const KinoProblem& p, const VectorXd& x) {
  for (Index i = 0; i < x.size(); ++i)
    if (!(x[i] >= p.state_bounds.lower[i] && x[i] <= p.state_bounds.upper[i])) return false;
  for (const auto& o : p.obstacles)
    if (!o.clears(x[p.position_x], x[p.position_z], p.obstacle_margin)) return false;
  return !p.certified || p.certified(x);
}

std::string invalidReason(const KinoProblem& p, const VectorXd& x) {
  const auto& names = p.model->states();
  for (Index i = 0; i < x.size(); ++i) {
    if (!(x[i] >= p.state_bounds.lower[i] && x[i] <= p.state_bounds.upper[i])) {
      std::ostringstream s;
      s << names[static_cast<std::size_t>(i)].name << " = " << x[i] << " outside [" << p.state_bounds.lower[i] << ", "
        << p.state_bounds.upper[i] << "]";
      return s.str();
    }
  }
  for (const auto& o : p.obstacles) {
    if (!o.clears(x[p.position_x], x[p.position_z], p.obstacle_margin)) {
      std::ostringstream s;
      s << "(" << x[p.position_x] << ", " << x[p.position_z] << ") is inside obstacle '" << o.name
        << "' inflated by the margin " << p.obstacle_margin;
      return s.str();
    }
  }
  if (p.certified && !p.certified(x)) return "scheduling coordinate outside the certified cells";
  return "";
}

KinoResult planKinodynamic(const KinoProblem& p, const KinoOptions& o) {
  p.validate();
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  KinoResult res;
  auto finish = [&](KinoResult r) {
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (const auto why = invalidReason(p, p.x_start); !why.empty()) {
    res.status = KinoStatus::kInvalidStart;
    res.message = "start is not valid: " + why;
    return finish(res);
  }
  if (const auto why = invalidReason(p, p.x_goal); !why.empty()) {
    res.status = KinoStatus::kInvalidGoal;
    res.message = "goal is not valid: " + why;
    return finish(res);
  }
  const int n = p.model->stateDim(), m = p.model->inputDim();
  const core::Box sbox = samplingBox(p);
  VectorXd w = p.distance_weight;
  if (w.size() == 0) {
    // Positions count fully, every other coordinate at 10 % of its sampling range: the tree
    // should spread in the x–z plane, not in velocity space.
    w = (sbox.width().array().square()).inverse().matrix();
    for (Index i = 0; i < w.size(); ++i)
      if (i != p.position_x && i != p.position_z) w[i] *= 0.01;
  }

  std::lock_guard<std::mutex> lock(omplMutex());
  std::ostringstream log;
  CaptureHandler handler(log);
  ompl::msg::OutputHandler* previous = ompl::msg::getOutputHandler();
  ompl::msg::useOutputHandler(&handler);
  struct Restore {
    ompl::msg::OutputHandler* prev;
    ~Restore() { ompl::msg::useOutputHandler(prev); }
  } restore{previous};
  seedOnce(o.seed);

  auto space = std::make_shared<WeightedSpace>(static_cast<unsigned>(n), w);
  ob::RealVectorBounds bounds(static_cast<unsigned>(n));
  for (int i = 0; i < n; ++i) {
    bounds.setLow(static_cast<unsigned>(i), sbox.lower[i]);
    bounds.setHigh(static_cast<unsigned>(i), sbox.upper[i]);
  }
  space->setBounds(bounds);
  auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, static_cast<unsigned>(m));
  ob::RealVectorBounds cb(static_cast<unsigned>(m));
  for (int j = 0; j < m; ++j) {
    cb.setLow(static_cast<unsigned>(j), p.input_bounds.lower[j]);
    cb.setHigh(static_cast<unsigned>(j), p.input_bounds.upper[j]);
  }
  cspace->setBounds(cb);

  oc::SimpleSetup ss(cspace);
  auto si = ss.getSpaceInformation();
  const core::DiscreteModel f(p.model, core::Discretization{core::DiscretizationMethod::kRk4, p.substeps, p.sample_time});
  ss.setStateValidityChecker([&p, n](const ob::State* st) { return isValidState(p, toEigen(st, n)); });
  ss.setStatePropagator([&f, &p, n, m](const ob::State* from, const oc::Control* c, double duration, ob::State* to) {
    VectorXd x = toEigen(from, n);
    const auto* cv = c->as<oc::RealVectorControlSpace::ControlType>()->values;
    const VectorXd u = Eigen::Map<const VectorXd>(cv, m);
    const int steps = std::max(1, static_cast<int>(std::lround(duration / p.sample_time)));
    VectorXd next(n);
    for (int s = 0; s < steps; ++s) {
      f.step<double>(x, u, next);
      x = next;
    }
    auto* out = to->as<ob::RealVectorStateSpace::StateType>()->values;
    for (int i = 0; i < n; ++i) out[i] = x[i];
  });
  si->setPropagationStepSize(p.sample_time);
  si->setMinMaxControlDuration(o.min_steps, o.max_steps);

  ob::ScopedState<> start(space);
  for (int i = 0; i < n; ++i) start[static_cast<unsigned>(i)] = p.x_start[i];
  ss.addStartState(start);
  core::Box gbox = sbox;
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(p.goal_tolerance[i])) {
      gbox.lower[i] = std::max(gbox.lower[i], p.x_goal[i] - p.goal_tolerance[i]);
      gbox.upper[i] = std::min(gbox.upper[i], p.x_goal[i] + p.goal_tolerance[i]);
    }
  }
  auto goal = std::make_shared<GoalBox>(si, p, gbox);
  ss.setGoal(goal);
  if (o.planner == KinoPlanner::kSst) {
    auto planner = std::make_shared<Sst>(si);
    planner->setGoalBias(o.goal_bias);
    planner->setSelectionRadius(o.selection_radius);
    planner->setPruningRadius(o.pruning_radius);
    ss.setPlanner(planner);
  } else {
    auto planner = std::make_shared<oc::RRT>(si);
    planner->setGoalBias(o.goal_bias);
    ss.setPlanner(planner);
  }
  ss.setup();

  ob::IterationTerminationCondition iters(o.iterations);
  // Progress (core/budget.hpp) at most every 0.5 s from the goal condition, which OMPL polls
  // once per planner iteration.
  auto last_report = std::chrono::steady_clock::now();
  const auto plan_start = last_report;
  const bool report = core::activeBudget() != nullptr;
  const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      ob::plannerOrTerminationCondition(iters, ob::timedPlannerTerminationCondition(o.seconds)),
      ob::PlannerTerminationCondition([&goal, &iters, &last_report, plan_start, report] {
        if (report) {
          const auto now = std::chrono::steady_clock::now();
          if (now - last_report >= std::chrono::milliseconds(500)) {
            last_report = now;
            core::reportProgress("plan: OMPL iteration " + std::to_string(iters.getTimesCalled()) + ", " +
                                 core::shortNumber(std::chrono::duration<double>(now - plan_start).count()) + " s");
          }
        }
        return goal->reached();
      }));
  const ob::PlannerStatus st = ss.solve(ptc);
  res.iterations = iters.getTimesCalled();
  res.log = log.str();
  if (st == ob::PlannerStatus::EXACT_SOLUTION || st == ob::PlannerStatus::APPROXIMATE_SOLUTION) {
    const oc::PathControl& path = ss.getSolutionPath();
    // Re-simulate the controls sample by sample: the path is then exactly the RK4 map's.
    Trajectory tr;
    tr.step = p.sample_time;
    VectorXd x = toEigen(path.getState(0), n), next(n);
    tr.x.push_back(x);
    for (std::size_t s = 0; s < path.getControlCount(); ++s) {
      const auto* cv = path.getControl(s)->as<oc::RealVectorControlSpace::ControlType>()->values;
      const VectorXd u = Eigen::Map<const VectorXd>(cv, m);
      const int steps = std::max(1, static_cast<int>(std::lround(path.getControlDuration(s) / p.sample_time)));
      for (int k = 0; k < steps; ++k) {
        f.step<double>(x, u, next);
        x = next;
        tr.u.push_back(u);
        tr.x.push_back(x);
      }
    }
    tr.u.push_back(p.u_goal);
    res.path = std::move(tr);
    res.goal_distance = goalDistance(p, res.path.x.back());
    res.status = res.goal_distance <= 1.0 + 1e-9 ? KinoStatus::kExact : KinoStatus::kApproximate;
    std::ostringstream msg;
    msg << toString(o.planner) << ": " << toString(res.status) << " after " << res.iterations << " iterations, "
        << res.path.intervals() << " samples, goal distance " << res.goal_distance << " (OMPL: " << st.asString()
        << ")";
    res.message = msg.str();
  } else {
    res.status = KinoStatus::kTimeout;
    res.message = toString(o.planner) + ": no path within the budget (" + std::to_string(res.iterations) +
                  " iterations, " + std::to_string(o.seconds) + " s); OMPL status " + st.asString();
  }
  return finish(res);
}

}  // namespace tubewalk::planning
