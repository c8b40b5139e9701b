#include "tubewalk/runtime/mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::runtime {

template class QpSolver<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Box bounds of an H-polytope whose rows are all ±c e_j (c > 0); throws InputError otherwise.
void boxOf(const core::HPolytope& p, int n, const std::string& field, VectorXd& lo, VectorXd& hi) {
  lo = VectorXd::Constant(n, -kInf);
  hi = VectorXd::Constant(n, kInf);
  if (p.rows() == 0) return;
  if (p.dim() != n)
    throw InputError(field + ".H", std::to_string(p.H.rows()) + "x" + std::to_string(p.H.cols()),
                     "must have n = " + std::to_string(n) + " columns");
  for (Index r = 0; r < p.rows(); ++r) {
    Index j = -1;
    int nonzero = 0;
    for (Index c = 0; c < n; ++c)
      if (p.H(r, c) != 0.0) {
        ++nonzero;
        j = c;
      }
    if (nonzero != 1)
      throw InputError(field + ".H[" + std::to_string(r) + "]", std::to_string(nonzero) + " non-zero entries",
                       "must be a box row (one non-zero): the QP takes box state constraints");
    const double c = p.H(r, j);
    const double b = p.h[r] / c;
    if (c > 0.0)
      hi[j] = std::min(hi[j], b);
    else
      lo[j] = std::max(lo[j], b);
  }
}

}  // namespace

const char* toString(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::kOptimal: return "optimal";
    case StepStatus::kSuboptimal: return "suboptimal";
    case StepStatus::kFallback: return "fallback";
    case StepStatus::kInvalidMeasurement: return "invalid_measurement";
  }
  return "unknown";
}

void TubeMpcOptions::validate(int n, int m) const {
  if (input_limits.dim() != 0) {
    if (input_limits.dim() != m)
      throw InputError("input_limits", std::to_string(input_limits.dim()) + " entries",
                       "must have m = " + std::to_string(m) + " entries");
    if (input_limits.empty()) throw InputError("input_limits", "lower > upper", "must have lower <= upper");
  }
  if (state_error_bound.size() != 0) {
    if (state_error_bound.size() != n)
      throw InputError("state_error_bound", std::to_string(state_error_bound.size()) + " entries",
                       "must have n = " + std::to_string(n) + " entries");
    if ((state_error_bound.array() < 0.0).any())
      throw InputError("state_error_bound", "negative entry", "must be >= 0");
  }
  if (max_iterations == 0 || max_iterations < -1)
    throw InputError("max_iterations", std::to_string(max_iterations), "must be >= 1 (or -1 for the design's)");
}

TubeMpc::TubeMpc(Scheduler scheduler, TubeMpcOptions options)
    : scheduler_(std::move(scheduler)),
      options_(std::move(options)),
      n_(scheduler_.stateDim()),
      m_(scheduler_.inputDim()),
      N_(scheduler_.horizon()) {
  options_.validate(n_, m_);
  const core::DesignArtifact& d = scheduler_.design();
  const core::TubeSets& sets = d.sets;
  // Tightened sets are usable when the design computed ΔX₋ (an uncertified or failed set
  // computation leaves them out: then the untightened boxes of the options apply).
  const bool have_sets = sets.computed && sets.tightened_state.rows() > 0;
  untightened_ = !have_sets;

  // Input limits U (absolute) and per-node margins.
  u_limits_ = sets.input_limits.dim() == m_ ? sets.input_limits : options_.input_limits;
  node_tight_lo_.assign(d.nodes.size(), VectorXd::Zero(m_));
  node_tight_hi_.assign(d.nodes.size(), VectorXd::Zero(m_));
  if (have_sets) {
    if (sets.input_tightening.size() != 0 && sets.input_tightening.size() != 2 * m_)
      throw InputError("sets.input_tightening", std::to_string(sets.input_tightening.size()) + " entries",
                       "must have 2m = " + std::to_string(2 * m_) + " entries");
    for (std::size_t i = 0; i < d.nodes.size(); ++i) {
      const VectorXd& t = d.nodes[i].input_tightening.size() == 2 * m_ ? d.nodes[i].input_tightening
                                                                       : sets.input_tightening;
      if (t.size() == 2 * m_) {
        node_tight_lo_[i] = t.head(m_);
        node_tight_hi_[i] = t.tail(m_);
      }
    }
  }
  // ΔU (relative input box the disturbance bound assumes), tightened by the node's margins.
  constexpr double kInfU = std::numeric_limits<double>::infinity();
  node_rel_lo_.assign(d.nodes.size(), VectorXd::Constant(m_, -kInfU));
  node_rel_hi_.assign(d.nodes.size(), VectorXd::Constant(m_, kInfU));
  fallback_rel_lo_ = VectorXd::Constant(m_, -kInfU);
  fallback_rel_hi_ = VectorXd::Constant(m_, kInfU);
  if (have_sets && sets.input_error.dim() != 0) {
    if (sets.input_error.dim() != m_)
      throw InputError("sets.input_error", std::to_string(sets.input_error.dim()) + " entries",
                       "must have m = " + std::to_string(m_) + " entries");
    if (!(sets.input_error.lower.array() <= 0.0).all() || !(sets.input_error.upper.array() >= 0.0).all())
      throw InputError("sets.input_error", "a bound of the wrong sign", "must contain 0 (lower <= 0 <= upper)");
    // The fallback keeps the applied input in u_ref ⊕ ΔU, untightened: its error may be anywhere.
    fallback_rel_lo_ = sets.input_error.lower;
    fallback_rel_hi_ = sets.input_error.upper;
    for (std::size_t i = 0; i < d.nodes.size(); ++i) {
      node_rel_lo_[i] = sets.input_error.lower + node_tight_lo_[i];
      node_rel_hi_[i] = sets.input_error.upper - node_tight_hi_[i];
    }
  }

  // State constraints ΔX₋ (boxes).
  if (have_sets) {
    boxOf(sets.tightened_state, n_, "sets.tightened_state", x_lo_, x_hi_);
  } else if (options_.state_error_bound.size() == n_) {
    x_lo_ = -options_.state_error_bound;
    x_hi_ = options_.state_error_bound;
  } else {
    x_lo_ = VectorXd::Constant(n_, -kInf);
    x_hi_ = VectorXd::Constant(n_, kInf);
  }

  // Per-node tubes (decision 131): every node's own ΔX₋,i and offsets of Z_i = {H e ≤ c_i}.
  per_node_tube_ = have_sets && sets.tube == "per_node" && sets.rpi.rows() > 0;
  if (per_node_tube_) {
    for (std::size_t i = 0; i < d.nodes.size(); ++i) {
      const std::string f = "nodes[" + std::to_string(i) + "].";
      VectorXd lo, hi;
      if (d.nodes[i].tightened_state.rows() == 0)
        throw InputError(f + "tightened_state", "(missing)", "sets.tube: per_node needs every node's tightened box");
      boxOf(d.nodes[i].tightened_state, n_, f + "tightened_state", lo, hi);
      node_x_lo_.push_back(lo);
      node_x_hi_.push_back(hi);
      if (d.nodes[i].tube_offsets.size() != sets.rpi.rows())
        throw InputError(f + "tube_offsets", std::to_string(d.nodes[i].tube_offsets.size()) + " entries",
                         "must have one per row of sets.rpi.H (" + std::to_string(sets.rpi.rows()) + ")");
      node_start_h_.push_back(d.nodes[i].tube_offsets);
    }
  }

  // Tube start Δx − x̄_0 ∈ Z_x  ⇔  (−H_Z)(x̄_0 − Δx) ≤ h_Z.
  use_tube_start_ = have_sets && d.mpc.tube_start == core::TubeStart::kPolytope && sets.rpi.rows() > 0;
  if (use_tube_start_) {
    if (sets.rpi.dim() != n_)
      throw InputError("sets.rpi.H", std::to_string(sets.rpi.H.cols()) + " columns",
                       "must have n = " + std::to_string(n_) + " columns");
    start_H_ = -sets.rpi.H;
    start_h_ = sets.rpi.h;
  }

  int terminal_rows = 0;
  for (const auto& nd : d.nodes) terminal_rows = std::max(terminal_rows, static_cast<int>(nd.terminal_set.rows()));

  QpDims dims;
  dims.nx = n_;
  dims.nu = m_;
  dims.horizon = N_;
  dims.start_capacity = std::max(1, static_cast<int>(start_H_.rows()));
  dims.terminal_capacity = std::max(1, terminal_rows);
  QpSettings settings;
  settings.max_iterations = options_.max_iterations > 0 ? options_.max_iterations : d.mpc.max_iterations;
  settings.tolerance = options_.tolerance > 0.0 ? options_.tolerance : d.mpc.tolerance;
  settings.screening = options_.qp_screening;
  if (const char* why = settings.validate()) throw InputError("mpc", "solver settings", why);
  qp_.resize(dims);
  solver_.setup(dims, settings);

  // Constant parts of the QP.
  for (int i = 0; i <= N_; ++i) {
    qp_.xlo[static_cast<std::size_t>(i)] = x_lo_;
    qp_.xhi[static_cast<std::size_t>(i)] = x_hi_;
  }
  if (use_tube_start_) {
    qp_.start = StartKind::kPolytope;
    qp_.n_start = static_cast<int>(start_H_.rows());
    qp_.H0.topRows(start_H_.rows()) = start_H_;
    qp_.h0.head(start_h_.size()) = start_h_;
  } else {
    qp_.start = StartKind::kFixed;
  }
  if (d.mpc.terminal == core::TerminalMode::kSoft) {
    qp_.zl.setConstant(n_, d.mpc.soft_l1);
    qp_.zq.setConstant(n_, 2.0 * d.mpc.soft_l2);  // ρ₂ s² = ½ (2ρ₂) s²
  }

  dx_ = VectorXd::Zero(n_);
  e_ = VectorXd::Zero(n_);
  Ke_ = VectorXd::Zero(m_);
}

bool TubeMpc::saturate(Eigen::Ref<VectorXd> u) const noexcept {
  if (u_limits_.dim() == 0) return false;
  bool changed = false;
  for (Index j = 0; j < u.size(); ++j) {
    const double c = std::clamp(u[j], u_limits_.lower[j], u_limits_.upper[j]);
    if (c != u[j]) changed = true;
    u[j] = c;
  }
  return changed;
}

void TubeMpc::fillStages(long k) noexcept {
  const bool have_u = u_limits_.dim() == m_;
  for (int i = 0; i < N_; ++i) {
    const std::size_t s = static_cast<std::size_t>(i);
    const long ki = k + i;
    qp_.A[s] = scheduler_.A(ki);
    qp_.B[s] = scheduler_.B(ki);
    qp_.L[s] = scheduler_.stateWeight(ki);
    qp_.R[s] = scheduler_.inputWeight(ki);
    if (have_u) {
      const std::size_t node = scheduler_.nodeIndex(ki);
      const VectorXd& ur = scheduler_.uRef(ki);
      qp_.ulo[s] = (u_limits_.lower + node_tight_lo_[node] - ur).cwiseMax(node_rel_lo_[node]);
      qp_.uhi[s] = (u_limits_.upper - node_tight_hi_[node] - ur).cwiseMin(node_rel_hi_[node]);
    }
  }
  qp_.P = scheduler_.terminalPenalty(k);
  if (per_node_tube_) {  // same sizes as at setup: copies, no allocation
    for (int i = 0; i <= N_; ++i) {
      const std::size_t node = scheduler_.nodeIndex(k + i);
      qp_.xlo[static_cast<std::size_t>(i)] = node_x_lo_[node];
      qp_.xhi[static_cast<std::size_t>(i)] = node_x_hi_[node];
    }
    if (use_tube_start_) qp_.h0.head(qp_.n_start) = node_start_h_[scheduler_.nodeIndex(k)];
  }
}

bool TubeMpc::buildQp(long k, const Eigen::Ref<const VectorXd>& x) noexcept {
  if (x.size() != n_ || !x.allFinite()) return false;
  core::wrappedError<double>(x, scheduler_.xRef(k), scheduler_.angleStates(), dx_);
  fillStages(k);
  if (use_tube_start_)
    qp_.e0 = dx_;
  else
    qp_.x0_fixed = dx_;
  switch (scheduler_.design().mpc.terminal) {
    case core::TerminalMode::kSet: {
      const core::HPolytope& xf = scheduler_.terminalSet(k);
      if (xf.rows() > 0) {
        qp_.terminal = TerminalKind::kPolytope;
        qp_.n_terminal = static_cast<int>(xf.rows());
        qp_.Hf.topRows(xf.rows()) = xf.H;
        qp_.hf.head(xf.rows()) = xf.h;
      } else {
        qp_.terminal = TerminalKind::kNone;
        qp_.n_terminal = 0;
      }
      break;
    }
    case core::TerminalMode::kSoft: qp_.terminal = TerminalKind::kSoftEquality; break;
    case core::TerminalMode::kNone: qp_.terminal = TerminalKind::kNone; break;
  }
  return true;
}

void TubeMpc::auxiliaryLaw(long k, Eigen::Ref<VectorXd> u, StepResult& res) noexcept {
  Ke_.noalias() = scheduler_.gain(k) * dx_;
  const VectorXd& ur = scheduler_.uRef(k);
  u = ur - Ke_;
  const bool have_u = u_limits_.dim() == m_;
  res.saturated = false;
  res.input_error_clamped = false;
  for (Index j = 0; j < m_; ++j) {
    const double raw = u[j];
    // u_ref ⊕ ΔU first, then U: the clamp to their intersection where they meet, U where not.
    double v = std::min(std::max(raw, ur[j] + fallback_rel_lo_[j]), ur[j] + fallback_rel_hi_[j]);
    if (v != raw) res.input_error_clamped = true;
    if (have_u) {
      if (raw < u_limits_.lower[j] || raw > u_limits_.upper[j]) res.saturated = true;
      v = std::clamp(v, u_limits_.lower[j], u_limits_.upper[j]);
    }
    u[j] = v;
  }
  if (!u.allFinite()) {  // gains × error overflowed: never hand NaN/Inf to the plant
    u = ur;
    saturate(u);
    res.command_refused = true;
  }
}

core::Refusal TubeMpc::pickUp(core::ReferenceExchange& exchange, long k, bool* adopted) noexcept {
  if (adopted != nullptr) *adopted = false;
  const core::ReferenceTrack* t = exchange.pending();
  if (t == nullptr) return core::Refusal::kNone;
  const core::Refusal why = scheduler_.admissible(*t, k);
  if (why != core::Refusal::kNone) {
    exchange.refuse(k, why);
    return why;
  }
  scheduler_.adopt(t);
  exchange.adopt(k);
  if (adopted != nullptr) *adopted = true;
  return why;
}

StepResult TubeMpc::step(long k, const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> u) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  StepResult res;
  res.node = scheduler_.nodeId(k);
  res.untightened = untightened_;
  if (u.size() != m_) {  // nothing can be written: the caller's buffer has the wrong size
    res.status = StepStatus::kInvalidMeasurement;
    return res;
  }
  if (!buildQp(k, x)) {
    // Refuse the measurement: feedforward only, nothing of x enters the state of the controller.
    res.status = StepStatus::kInvalidMeasurement;
    u = scheduler_.uRef(k);
    res.saturated = saturate(u);
    have_previous_ = false;
    res.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }
  res.no_terminal_set = scheduler_.design().mpc.terminal == core::TerminalMode::kSet && qp_.terminal == TerminalKind::kNone;

  WarmStart warm = WarmStart::kCold;
  if (options_.warm_start && have_previous_) {
    if (k == previous_k_ + 1)
      warm = WarmStart::kShifted;
    else if (k == previous_k_)
      warm = WarmStart::kPrevious;
  }
  const SolveStatus st = solver_.solve(qp_, warm);
  const QpInfo& info = solver_.info();
  res.qp_status = st;
  res.iterations = info.iterations;
  bool usable = isUsable(st);
  if (usable) {
    const Solution& sol = solver_.solution();
    e_ = dx_ - sol.x[0];
    Ke_.noalias() = scheduler_.gain(k) * e_;
    u = scheduler_.uRef(k) + sol.u[0] - Ke_;
    usable = u.allFinite();
  }
  if (usable) {
    res.status = st == SolveStatus::kSolved ? StepStatus::kOptimal : StepStatus::kSuboptimal;
    res.objective = info.objective;
    have_previous_ = true;
    previous_k_ = k;
    res.saturated = saturate(u);
  } else {
    res.status = StepStatus::kFallback;
    auxiliaryLaw(k, u, res);
    have_previous_ = false;
  }
  res.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tubewalk::runtime
