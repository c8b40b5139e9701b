#include "tubewalk/runtime/scheduler.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/expression_model.hpp"
#include "tubewalk/core/jacobian_correction.hpp"
#include "tubewalk/core/model_registry.hpp"

namespace tubewalk::runtime {
namespace {

std::string sizeText(const MatrixXd& M) { return std::to_string(M.rows()) + "x" + std::to_string(M.cols()); }

void demandSize(const MatrixXd& M, Index rows, Index cols, const std::string& field, const std::string& source) {
  if (M.rows() != rows || M.cols() != cols)
    throw InputError(field, sizeText(M), "must be " + std::to_string(rows) + "x" + std::to_string(cols), source);
  if (!M.allFinite()) throw InputError(field, "non-finite entry", "must be finite", source);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// D W D with D = diag(√f) (f empty: W).
MatrixXd scaledWeight(const MatrixXd& W, const VectorXd& f) {
  if (f.size() == 0) return W;
  const VectorXd d = f.cwiseSqrt();
  return d.asDiagonal() * W * d.asDiagonal();
}

/// λ_min(W − W') with W' = D W D; W' ⪯ W when ≥ −1e-12·max(1, ‖W‖).
double coverMargin(const MatrixXd& W, const MatrixXd& Ws) {
  const MatrixXd E = 0.5 * ((W - Ws) + (W - Ws).transpose());
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(E, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

}  // namespace

void WeightSchedule::validate(int n, int m) const {
  const auto where = [&](std::size_t p) { return phases[p].line; };
  if (!std::isfinite(ramp) || ramp < 0.0) throw InputError(field + ".ramp", num(ramp), "must be a finite number >= 0 (s)", file);
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const WeightPhase& ph = phases[p];
    const std::string f = field + ".phases[" + std::to_string(p) + "]";
    if (p == 0 && ph.start != 0.0)
      throw InputError(f + ".from", num(ph.start), "the first phase must start at 0 s", file, where(p));
    if (p > 0) {
      const double prev = phases[p - 1].start;
      if (!std::isfinite(ph.start) || !(ph.start > prev) || ph.start < prev + ramp)
        throw InputError(f + ".from", num(ph.start),
                         "must be later than the previous phase's start (" + num(prev) + " s) by at least the ramp (" +
                             num(ramp) + " s)",
                         file, where(p));
    }
    const auto check = [&](const VectorXd& v, int dim, const std::string& key) {
      if (v.size() == 0) return;
      if (v.size() != dim)
        throw InputError(f + "." + key, std::to_string(v.size()) + " factors", "must have " + std::to_string(dim) + " factors",
                         file, where(p));
      for (Index j = 0; j < v.size(); ++j)
        if (!std::isfinite(v[j]) || !(v[j] > 0.0) || v[j] > 1.0)
          throw InputError(f + "." + key + "[" + std::to_string(j) + "]", num(v[j]),
                           "weight factors must be in (0, 1]: the design certifies its own weights L, R, and only "
                           "L' <= L, R' <= R keep the LMI (9) decrease condition (docs/decisions.md 41)",
                           file, where(p));
    };
    check(ph.state_factor, n, "state");
    check(ph.input_factor, m, "input");
  }
}

void WeightSchedule::blendAt(double t, int& phase, double& s) const noexcept {
  phase = 0;
  s = 1.0;
  for (std::size_t p = 1; p < phases.size(); ++p)
    if (t >= phases[p].start - 1e-9 * std::max(1.0, std::abs(phases[p].start))) phase = static_cast<int>(p);  // rounding
  if (phase == 0) return;
  const double tau = ramp > 0.0 ? std::clamp((t - phases[static_cast<std::size_t>(phase)].start) / ramp, 0.0, 1.0) : 1.0;
  s = tau * tau * (3.0 - 2.0 * tau);
}

WalkError checkWalk(const core::DesignArtifact& design, const std::vector<int>& walk) {
  WalkError e;
  for (std::size_t k = 0; k < walk.size(); ++k) {
    const core::NodeDesign* node = design.node(walk[k]);
    if (node == nullptr) {
      e.valid = false;
      e.sample = static_cast<int>(k);
      e.pair = {k > 0 ? walk[k - 1] : -1, walk[k]};
      e.message = "sample " + std::to_string(k) + ": node " + std::to_string(walk[k]) + " is not a node of the design";
      return e;
    }
    if (k == 0) continue;
    const core::NodeDesign* prev = design.node(walk[k - 1]);
    if (std::find(prev->successors.begin(), prev->successors.end(), walk[k]) == prev->successors.end()) {
      e.valid = false;
      e.sample = static_cast<int>(k);
      e.pair = {walk[k - 1], walk[k]};
      e.message = "sample " + std::to_string(k) + ": edge " + std::to_string(walk[k - 1]) + " -> " +
                  std::to_string(walk[k]) + " is not in the design graph";
      return e;
    }
  }
  return e;
}

Scheduler::Scheduler(const core::DesignArtifact& design, const core::Reference& reference, const std::string& source,
                     WeightSchedule weights)
    : design_(design), reference_(reference), weights_(std::move(weights)) {
  const std::string design_src = design_.problem_file.empty() ? "design" : "design of " + design_.problem_file;
  if (design_.nodes.empty()) throw InputError("nodes", "[]", "the design has no nodes", design_src);
  if (design_.mpc.horizon < 1)
    throw InputError("mpc.horizon", std::to_string(design_.mpc.horizon), "must be >= 1", design_src);
  horizon_ = design_.mpc.horizon;
  sample_time_ = design_.sample_time;

  std::map<std::string, double> params(design_.model_parameters.begin(), design_.model_parameters.end());
  if (design_.model_definition) core::registerModelDefinition(*design_.model_definition);
  std::shared_ptr<const core::ContinuousModel> model = core::makeModel(design_.model, params);
  core::Discretization disc;
  disc.method = core::parseDiscretizationMethod(design_.discretization);
  disc.substeps = design_.substeps;
  disc.sample_time = design_.sample_time;
  const core::DiscreteModel map(model, disc);
  n_ = map.stateDim();
  m_ = map.inputDim();

  // Names: the reference must be in the model's coordinate order.
  const auto check_names = [&](const std::vector<std::string>& ref, const std::vector<std::string>& des,
                               const std::vector<std::string>& mod, const char* what) {
    const std::vector<std::string>& expected = des.empty() ? mod : des;
    if (ref.empty()) return;
    if (ref != expected) {
      std::string e, r;
      for (const auto& s : expected) e += (e.empty() ? "" : " ") + s;
      for (const auto& s : ref) r += (r.empty() ? "" : " ") + s;
      throw InputError(what, r, std::string("must match the design's names: ") + e, source);
    }
  };
  check_names(reference_.state_names, design_.state_names, model->stateNames(), "state names");
  check_names(reference_.input_names, design_.input_names, model->inputNames(), "input names");
  if (reference_.size() < 1) throw InputError("samples", "0", "the reference needs at least one sample", source);
  reference_.validate(source);
  for (std::size_t k = 0; k < reference_.x.size(); ++k) {
    if (reference_.x[k].size() != n_ || reference_.u[k].size() != m_)
      throw InputError("sample " + std::to_string(k), std::to_string(reference_.x[k].size()) + "+" +
                           std::to_string(reference_.u[k].size()),
                       "must have " + std::to_string(n_) + " states and " + std::to_string(m_) + " inputs", source);
    if (!reference_.x[k].allFinite() || !reference_.u[k].allFinite())
      throw InputError("sample " + std::to_string(k), "non-finite", "x_ref and u_ref must be finite", source);
    const double expected_t = reference_.t[0] + static_cast<double>(k) * sample_time_;
    if (std::abs(reference_.t[k] - expected_t) > 1e-6 * sample_time_ + 1e-9)
      throw InputError("t", std::to_string(reference_.t[k]),
                       "sample " + std::to_string(k) + ": samples must be spaced by the design sample time " +
                           std::to_string(sample_time_) + " s",
                       source);
  }

  // Design matrices.
  for (std::size_t i = 0; i < design_.nodes.size(); ++i) {
    const core::NodeDesign& nd = design_.nodes[i];
    const std::string f = "nodes[" + std::to_string(i) + "].";
    demandSize(nd.K, m_, n_, f + "K", design_src);
    demandSize(nd.P, n_, n_, f + "P", design_src);
    demandSize(nd.L, n_, n_, f + "L", design_src);
    demandSize(nd.R, m_, m_, f + "R", design_src);
    if (nd.terminal_set.rows() > 0 && nd.terminal_set.dim() != n_)
      throw InputError(f + "terminal_set.H", sizeText(nd.terminal_set.H), "must have " + std::to_string(n_) + " columns",
                       design_src);
    if (nd.input_tightening.size() != 0 && nd.input_tightening.size() != 2 * m_)
      throw InputError(f + "input_tightening", std::to_string(nd.input_tightening.size()) + " entries",
                       "must have 2m = " + std::to_string(2 * m_) + " entries", design_src);
  }

  // Walk.
  const WalkError we = checkWalk(design_, reference_.node);
  if (!we.valid)
    throw InputError("node", std::to_string(we.pair.first) + " -> " + std::to_string(we.pair.second), we.message,
                     source);
  // A node with a plant-map correction (decision 106) adds it at every reference point: the
  // same affine function of (p(x, u), u) whose range the node's polytope covers.
  std::optional<core::AffineJacobianParametrization> par;
  for (std::size_t i = 0; i < design_.nodes.size(); ++i) {
    const core::NodeDesign& nd = design_.nodes[i];
    if (nd.jacobian_correction.size() == 0) continue;
    if (!par) par = model->affineJacobian();
    const std::string f = "nodes[" + std::to_string(i) + "].jacobian_correction";
    if (!par)
      throw InputError(f, "present", "needs a model with an affine Jacobian parametrisation (" + model->name() + " has none)",
                       design_src);
    demandSize(nd.jacobian_correction, (1 + par->count() + m_) * n_, n_ + m_, f + ".C", design_src);
  }
  // Samples, node indices and the prediction Jacobians at the reference points (the same map as
  // the design, with the node's correction) in the scheduler's own track.
  own_.allocate(n_, m_, reference_.size());
  for (std::size_t k = 0; k < reference_.x.size(); ++k) {
    const core::NodeDesign* nd = design_.node(reference_.node[k]);
    own_.x[k] = reference_.x[k];
    own_.u[k] = reference_.u[k];
    own_.node[k] = reference_.node[k];
    own_.node_index[k] = static_cast<int>(nd - design_.nodes.data());
    map.jacobians(reference_.x[k], reference_.u[k], own_.A[k], own_.B[k]);
    if (nd->jacobian_correction.size() > 0)
      core::applyJacobianCorrection(*par, nd->jacobian_correction, reference_.x[k], reference_.u[k], own_.A[k], own_.B[k]);
  }
  own_.t0 = reference_.t.front();
  own_.sample_time = sample_time_;
  own_.length = reference_.size();

  angle_states_ = design_.angle_states;
  if (angle_states_.size() != static_cast<std::size_t>(n_)) angle_states_ = model->angleMask();

  if (!weights_.empty()) setupWeights();
}

void Scheduler::setupWeights() {
  const WeightSchedule& ws = weights_;
  ws.validate(n_, m_);
  const std::size_t samples = static_cast<std::size_t>(own_.length);
  const double t_end = static_cast<double>(samples - 1) * sample_time_;
  // Per phase and node: the scaled weights, each checked to lie below the design's.
  const std::size_t phases = ws.phases.size(), nodes = design_.nodes.size();
  std::vector<MatrixXd> Lp(phases * nodes), Rp(phases * nodes);
  for (std::size_t p = 0; p < phases; ++p) {
    const WeightPhase& ph = ws.phases[p];
    const std::string f = ws.field + ".phases[" + std::to_string(p) + "]";
    if (ph.start > t_end + 1e-9)
      throw InputError(f + ".from", num(ph.start),
                       "must be before the end of the reference (" + num(t_end) + " s after its first sample)", ws.file,
                       ph.line);
    for (std::size_t i = 0; i < nodes; ++i) {
      const core::NodeDesign& nd = design_.nodes[i];
      MatrixXd& L = Lp[p * nodes + i];
      MatrixXd& R = Rp[p * nodes + i];
      L = scaledWeight(nd.L, ph.state_factor);
      R = scaledWeight(nd.R, ph.input_factor);
      const double mL = coverMargin(nd.L, L), mR = coverMargin(nd.R, R);
      if (mL < -1e-12 * std::max(1.0, nd.L.norm()))
        throw InputError(f + ".state", "node " + std::to_string(nd.id) + ": lambda_min(L - L') = " + num(mL),
                         "the scaled weight must not exceed the design's L (L' <= L keeps the LMI (9) decrease "
                         "condition; with a non-diagonal L not every factor vector does)",
                         ws.file, ph.line);
      if (mR < -1e-12 * std::max(1.0, nd.R.norm()))
        throw InputError(f + ".input", "node " + std::to_string(nd.id) + ": lambda_min(R - R') = " + num(mR),
                         "the scaled weight must not exceed the design's R (R' <= R keeps the LMI (9) decrease "
                         "condition; with a non-diagonal R not every factor vector does)",
                         ws.file, ph.line);
    }
  }
  L_.resize(samples);
  R_.resize(samples);
  phase_.resize(samples);
  blend_.resize(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    int p = 0;
    double s = 1.0;
    ws.blendAt(static_cast<double>(k) * sample_time_, p, s);
    const std::size_t i = static_cast<std::size_t>(own_.node_index[k]);
    const std::size_t cur = static_cast<std::size_t>(p) * nodes + i;
    if (p == 0 || s >= 1.0) {
      L_[k] = Lp[cur];
      R_[k] = Rp[cur];
    } else {  // convex combination of two covered weights: covered
      const std::size_t prev = static_cast<std::size_t>(p - 1) * nodes + i;
      L_[k] = (1.0 - s) * Lp[prev] + s * Lp[cur];
      R_[k] = (1.0 - s) * Rp[prev] + s * Rp[cur];
    }
    phase_[k] = p;
    blend_[k] = s;
  }
  scheduled_ = true;
}

int Scheduler::sample(long k) const noexcept {
  const long last = static_cast<long>(track().length) - 1;
  return static_cast<int>(std::clamp(k, 0L, last));
}

double Scheduler::time(long k) const noexcept { return track().t0 + static_cast<double>(k) * sample_time_; }

namespace {
bool close(const VectorXd& a, const VectorXd& b) noexcept {
  for (Index i = 0; i < a.size(); ++i)
    if (!(std::abs(a[i] - b[i]) <= 1e-12 * std::max(1.0, std::abs(b[i])))) return false;
  return true;
}
}  // namespace

core::Refusal Scheduler::admissible(const core::ReferenceTrack& t, long k) const noexcept {
  if (scheduled_) return core::Refusal::kSchedule;
  if (t.n != n_ || t.m != m_ || t.length < 1 || t.length > t.capacity() ||
      !(std::abs(t.sample_time - sample_time_) <= 1e-12 * sample_time_) ||
      !(std::abs(t.t0 - track().t0) <= 1e-9 * std::max(1.0, std::abs(track().t0))))
    return core::Refusal::kMismatch;
  const long ks = t.splice_sample;
  if (ks < k) return core::Refusal::kSplicePassed;
  if (ks >= t.length) return core::Refusal::kMismatch;
  for (long j = std::max(k, 0L); j <= ks; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    if (t.x[ju].size() != n_ || t.u[ju].size() != m_) return core::Refusal::kMismatch;
    if (!close(t.x[ju], xRef(j)) || !close(t.u[ju], uRef(j)) || t.node[ju] != nodeId(j))
      return core::Refusal::kDiscontinuous;
  }
  const long nodes = static_cast<long>(design_.nodes.size());
  for (long j = std::max(k, 0L); j < t.length; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const int ni = t.node_index[ju];
    if (ni < 0 || ni >= nodes || design_.nodes[static_cast<std::size_t>(ni)].id != t.node[ju]) return core::Refusal::kWalk;
    if (j == std::max(k, 0L)) continue;
    const auto& succ = design_.nodes[static_cast<std::size_t>(t.node_index[ju - 1])].successors;
    if (std::find(succ.begin(), succ.end(), t.node[ju]) == succ.end()) return core::Refusal::kWalk;
  }
  return core::Refusal::kNone;
}

}  // namespace tubewalk::runtime
