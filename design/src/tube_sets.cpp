// Orchestration of the tube sets of SPEC §5: disturbance → RPI → tightening → terminal sets,
// with a check that can fail for each of them.
#include "tubewalk/design/tube_sets.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/verify.hpp"
#include "proof_duals.hpp"

namespace tubewalk::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMuTarget = 0.05;  ///< stop the RPI iteration once the inflation is ≤ 5 %
/// Relative slack every proved set certificate must keep (issue 12, decision 51).
constexpr double kProofSlack = 1e-6;
/// Outward inflation of W's computed boxes before they enter a proof: covers the rounding of their
/// own computation and of the Jacobian vertices (both of order 1e-15 relative).
constexpr double kWRel = 1e-9, kWAbs = 1e-12;
/// Terminal sets: contraction λ of Φ X(i) ⊆ λ X(j) and shrink δ of C(i) for the maximal sets, so
/// that their proved checks keep a slack (without them the maximal set touches both by construction).
constexpr double kTerminalContraction = 1.0 - 1e-5;
constexpr double kTerminalShrink = 1e-5;

std::string stateName(const TubeSetInput& in, Index j) {
  const auto k = static_cast<std::size_t>(j);
  return k < in.state_names.size() ? in.state_names[k] : "state " + std::to_string(j);
}
std::string inputName(const TubeSetInput& in, Index j) {
  const auto k = static_cast<std::size_t>(j);
  return k < in.input_names.size() ? in.input_names[k] : "input " + std::to_string(j);
}

std::string fmt(double v, int prec = 4) {
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
}

std::string nameOf(const std::vector<std::string>& names, Index i, const char* prefix) {
  if (static_cast<std::size_t>(i) < names.size()) return names[static_cast<std::size_t>(i)];
  return std::string(prefix) + std::to_string(i);
}

/// Drops template rows that are redundant in every node's set {T e ≤ c_i} (probed one after the
/// other against the rows kept so far, as removeRedundantRows does for one set), so that every
/// node keeps the same rows H (the runtime's start polytope has one H) and no set changes.
void pruneCommonRows(MatrixXd& T, std::vector<VectorXd>& c, core::LpSolver& lp) {
  constexpr double kRelax = 1.0, kTol = 1e-9;
  const Index r = T.rows(), n = T.cols();
  std::vector<bool> keep(static_cast<std::size_t>(r), true);
  for (Index k = 0; k < r; ++k) {
    Index cnt = 0;
    for (Index q = 0; q < r; ++q) cnt += keep[static_cast<std::size_t>(q)] ? 1 : 0;
    MatrixXd H(cnt, n);
    bool redundant = true;
    for (std::size_t i = 0; i < c.size() && redundant; ++i) {
      VectorXd h(cnt);
      Index at = 0;
      for (Index q = 0; q < r; ++q) {
        if (!keep[static_cast<std::size_t>(q)]) continue;
        H.row(at) = T.row(q);
        h[at] = q == k ? c[i][q] + kRelax * (1.0 + std::abs(c[i][q])) : c[i][q];
        ++at;
      }
      const core::LpResult res = lp.maximize(T.row(k).transpose(), H, h);
      redundant = res.optimal() && res.value <= c[i][k] + kTol * (1.0 + std::abs(c[i][k]));
    }
    if (redundant) keep[static_cast<std::size_t>(k)] = false;
  }
  Index cnt = 0;
  for (bool b : keep) cnt += b ? 1 : 0;
  MatrixXd T2(cnt, n);
  std::vector<VectorXd> c2(c.size(), VectorXd(cnt));
  Index at = 0;
  for (Index q = 0; q < r; ++q) {
    if (!keep[static_cast<std::size_t>(q)]) continue;
    T2.row(at) = T.row(q);
    for (std::size_t i = 0; i < c.size(); ++i) c2[i][at] = c[i][q];
    ++at;
  }
  T = std::move(T2);
  c = std::move(c2);
}

/// sets.tube: per_node (decision 131): Z_i = {T e ≤ c_i} from templateRpiPerNode, pruned to the rows
/// some node needs, LP-checked and proved per edge (verified::graphRpiCheck) with the inflation
/// rule of the common tube (all offsets scaled by the smallest 1 + s that leaves the proof its
/// slack). Fills res (RPI facts, proof, the envelope Z_env = {T e ≤ max_i c_i} as sets.rpi and its
/// proved box as rpi_box, per node tube and tube_box) and Zn. Returns a reason when no set came out.
std::string perNodeTubes(const TubeSetInput& in, const std::vector<core::Box>& W, const MatrixXd& T0,
                         const std::vector<std::vector<MatrixXd>>& loops, const std::vector<VectorXd>& wsup,
                         const std::vector<std::vector<int>>& succ,
                         const std::vector<std::vector<verified::IMatrix>>& iloops, const std::vector<core::Box>& Wv,
                         const graph::SetOptions& opt, core::LpSolver& lp, TubeSetResult& res,
                         std::vector<core::HPolytope>& Zn, core::HPolytope& Zenv) {
  const std::size_t N = in.nodes.size();
  PerNodeRpiResult rpi = templateRpiPerNode(T0, loops, wsup, succ, opt.max_iterations, kMuTarget, lp);
  res.rpi_iterations = rpi.iterations;
  res.rpi_tau = rpi.tau;
  res.rpi_mu = rpi.mu;
  if (rpi.offsets.size() != N) return "per-node RPI sets: " + rpi.message;
  MatrixXd T = T0;
  std::vector<VectorXd> c = rpi.offsets;
  pruneCommonRows(T, c, lp);
  {
    std::vector<VectorXd> wz(N, VectorXd(T.rows()));
    for (std::size_t i = 0; i < N; ++i)
      for (Index j = 0; j < T.rows(); ++j) wz[i][j] = W[i].support(T.row(j).transpose());
    res.rpi_worst_violation = rpiViolationPerNode(T, c, loops, wz, succ, lp);
  }
  res.rpi_lp_certified = rpi.certified && res.rpi_worst_violation <= 0.0;
  auto setsOf = [&](double s) {
    std::vector<core::HPolytope> out(N);
    for (std::size_t i = 0; i < N; ++i) out[i] = core::HPolytope(T, c[i] * (1.0 + s));
    return out;
  };
  std::vector<core::HPolytope> Zs = setsOf(0.0);
  verified::CheckResult chk = verified::graphRpiCheck(Zs, iloops, Wv, succ, kProofSlack);
  double used = 0.0;
  for (double s : {1e-5, 1e-4, 1e-3, 1e-2}) {
    if (chk.holds) break;
    std::vector<core::HPolytope> Z2 = setsOf(s);
    verified::CheckResult c2 = verified::graphRpiCheck(Z2, iloops, Wv, succ, kProofSlack);
    if (c2.holds) {
      Zs = std::move(Z2);
      chk = c2;
      used = s;
    }
  }
  res.proof.rpi = chk;
  res.proof.rpi_inflation = used;
  res.rpi_certified = chk.holds;
  Zn = Zs;
  VectorXd env = Zs.front().h;
  for (const core::HPolytope& z : Zs) env = env.cwiseMax(z.h);
  Zenv = core::HPolytope(T, env);
  res.sets.rpi = Zenv;
  {
    verified::VerifiedPolytope VZ(Zenv);
    if (!VZ.ok()) return "per-node RPI envelope: " + VZ.why();
    res.rpi_box = VZ.box();
  }
  for (std::size_t i = 0; i < N; ++i) {
    verified::VerifiedPolytope V(Zs[i]);
    if (!V.ok()) return "Z_" + std::to_string(in.nodes[i].ldi.id) + ": " + V.why();
    res.nodes[i].tube = Zs[i];
    res.nodes[i].tube_box = V.box();
  }
  if (!res.rpi_certified)
    res.message = "per-node Z_i not certified: " +
                  (!res.rpi_lp_certified && !rpi.message.empty()
                       ? rpi.message
                       : "proved check fails (worst relative slack " + fmt(chk.worst_slack) + " < " + fmt(kProofSlack) +
                             " at " + chk.where + ")");
  return "";
}

}  // namespace

std::string toString(TubeSetStatus s) {
  switch (s) {
    case TubeSetStatus::kCertified: return "certified";
    case TubeSetStatus::kNotCertified: return "not certified";
    case TubeSetStatus::kInfeasible: return "infeasible";
  }
  return "not certified";
}

TubeSetResult computeTubeSets(const TubeSetInput& in, const graph::SetOptions& opt, core::LpSolver& lp) {
  const auto t0 = std::chrono::steady_clock::now();
  TubeSetResult res;
  auto finish = [&](TubeSetStatus st, const std::string& msg) {
    res.status = st;
    if (!msg.empty()) res.message = res.message.empty() ? msg : res.message + "; " + msg;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.sets.computed = true;
    res.sets.certified = st == TubeSetStatus::kCertified;
    res.sets.seconds = res.seconds;
    res.sets.message = res.message;
    return res;
  };
  if (in.nodes.empty()) return finish(TubeSetStatus::kNotCertified, "no nodes");
  const Index n = in.state_error.dim();
  const Index m = in.input_limits.dim();
  const std::size_t N = in.nodes.size();
  for (const TubeNodeInput& nd : in.nodes) {
    TUBEWALK_DEMAND(nd.K.rows() == m && nd.K.cols() == n, "computeTubeSets: K size");
    TUBEWALK_DEMAND(nd.ldi.A_nominal.rows() == n && nd.ldi.B_nominal.cols() == m, "computeTubeSets: nominal sizes");
    TUBEWALK_DEMAND(!nd.ldi.vertices.empty(), "computeTubeSets: node without vertices");
  }
  const core::Box Unom = in.input_error.dim() == m ? in.input_error : core::Box(VectorXd::Zero(m), VectorXd::Zero(m));

  res.sets.state_constraints = core::HPolytope::fromBox(in.state_error);
  res.sets.input_limits = in.input_limits;
  res.sets.tube = opt.tube == "per_node" ? "per_node" : "common";  // also when the sets fail early

  // 1. Effective disturbance per node.
  std::vector<core::Box> W(N);
  res.nodes.resize(N);
  for (std::size_t i = 0; i < N; ++i) {
    res.nodes[i] = NodeTubeReport{};
    computeNodeDisturbance(in, i, opt, res.nodes[i]);
    W[i] = res.nodes[i].effective;
  }
  core::reportProgress("tube sets: W of " + std::to_string(N) + " nodes bounded");

  // 1b. Lower bound of every RPI set: the walk may stay at a node with a self-loop, so Z_x must
  // contain the minimal RPI set of the nominal closed loop Φ_i = A_i − B_i K_i with W_i, whose
  // support is Σ_k h_{W_i}((Φ_iᵏ)ᵀ d). If that already exceeds ΔX, the tube cannot fit: a fast
  // and certain infeasibility result, with the offending coordinate.
  res.rpi_lower_support = VectorXd::Zero(n);
  std::string lower_fail;
  double lower_worst = 0.0;
  for (std::size_t i = 0; i < N; ++i) {
    const TubeNodeInput& nd = in.nodes[i];
    if (std::find(nd.successors.begin(), nd.successors.end(), nd.ldi.id) == nd.successors.end()) continue;
    const MatrixXd PhiT = (nd.ldi.A_nominal - nd.ldi.B_nominal * nd.K).transpose();
    for (Index j = 0; j < n; ++j)
      for (int sign : {1, -1}) {
        VectorXd d = static_cast<double>(sign) * VectorXd::Unit(n, j);
        double sum = 0.0;
        const double bound = sign > 0 ? in.state_error.upper[j] : -in.state_error.lower[j];
        for (int k = 0; k < 20000; ++k) {
          const double inc = W[i].support(d);
          sum += inc;
          if (std::abs(inc) <= 1e-9 * std::max(1e-12, std::abs(sum)) || sum > 1e3 * bound) break;
          d = PhiT * d;
        }
        res.rpi_lower_support[j] = std::max(res.rpi_lower_support[j], sum);
        const double ratio = sum / std::max(bound, 1e-300);
        res.rpi_lower_bound = std::max(res.rpi_lower_bound, ratio);
        res.nodes[i].rpi_lower_ratio = std::max(res.nodes[i].rpi_lower_ratio, ratio);
        if (sum > bound && ratio >= lower_worst) {
          lower_worst = ratio;
          const std::string nm = stateName(in, j);
          lower_fail = "state constraint " + nm + " (" + (sign > 0 ? "upper" : "lower") +
                       "): " + (opt.tube == "per_node" ? "the tube Z_" + std::to_string(nd.ldi.id) + " of node " + std::to_string(nd.ldi.id)
                                                                : std::string("every RPI tube")) +
                       " needs at least " + fmt(sum) + " (minimal RPI set of node " +
                       std::to_string(nd.ldi.id) + "'s nominal loop with its W) but bounds.state_error." + nm +
                       " = " + fmt(bound) + ". To move it: raise bounds.state_error." + nm + " to at least " +
                       fmt(sum) + ", shrink bounds.disturbance (or the Jacobian region: jacobian_ranges, cells), "
                       "or weight " + nm + " more in weights.L for a faster loop; or fly without tube sets "
                       "(--no-sets: untightened constraints, not certified)";
        }
      }
  }
  if (!lower_fail.empty()) return finish(TubeSetStatus::kInfeasible, lower_fail);

  // 2. RPI tube common to all nodes.
  std::vector<MatrixXd> Ks, Ps;
  std::vector<std::vector<MatrixXd>> loops(N);
  for (std::size_t i = 0; i < N; ++i) {
    Ks.push_back(in.nodes[i].K);
    Ps.push_back(in.nodes[i].P);
    loops[i] = closedLoops(in.nodes[i].ldi, in.nodes[i].K);
  }
  std::vector<VectorXd> extra = opt.extra_directions;
  for (std::size_t i = 0; i < N && opt.template_powers > 0; ++i) {
    const MatrixXd PhiT = (in.nodes[i].ldi.A_nominal - in.nodes[i].ldi.B_nominal * in.nodes[i].K).transpose();
    for (Index j = 0; j < n; ++j) {
      VectorXd d = VectorXd::Unit(n, j);
      for (int k = 1; k <= opt.template_powers; ++k) {
        d = PhiT * d;
        const double nd = d.norm();
        if (!(nd > 1e-12)) break;
        d /= nd;
        extra.push_back(d);
      }
    }
  }
  const MatrixXd T = templateDirections(n, Ks, Ps, extra);
  std::vector<VectorXd> wsup(N, VectorXd(T.rows()));
  for (std::size_t i = 0; i < N; ++i)
    for (Index j = 0; j < T.rows(); ++j) wsup[i][j] = W[i].support(T.row(j).transpose());
  std::vector<std::vector<verified::IMatrix>> iloops(N);
  std::vector<core::Box> Wv(N);
  for (std::size_t i = 0; i < N; ++i) {
    for (const auto& v : in.nodes[i].ldi.vertices) iloops[i].push_back(verified::closedLoopEnclosure(v.A, v.B, in.nodes[i].K));
    Wv[i] = verified::inflated(W[i], kWRel, kWAbs);
  }
  res.proof.w_inflation_rel = kWRel;
  res.proof.w_inflation_abs = kWAbs;
  res.proof.slack_required = kProofSlack;
  std::vector<std::vector<int>> succ(N);  // successor indices (self-loops included)
  for (std::size_t i = 0; i < N; ++i)
    for (int id : in.nodes[i].successors)
      for (std::size_t k = 0; k < N; ++k)
        if (in.nodes[k].ldi.id == id) succ[i].push_back(static_cast<int>(k));
  const bool per_node = opt.tube == "per_node";
  core::HPolytope Z;                   // common: Z_x; per node: the envelope {T e ≤ max_i c_i} ⊇ every Z_i
  std::vector<core::HPolytope> Zn(N);  // the tube of each node (common: Z_x for all)
  verified::SupportMultipliers rpi_multipliers;  // of the Z_x proof's LPs (common tube), for X_f = α Z_x (decision 161)
  if (per_node) {
    if (auto fail = perNodeTubes(in, W, T, loops, wsup, succ, iloops, Wv, opt, lp, res, Zn, Z); !fail.empty())
      return finish(TubeSetStatus::kNotCertified, fail);
  } else {
    RpiResult rpi = templateRpi(T, loops, wsup, opt.max_iterations, kMuTarget, lp);
    res.rpi_iterations = rpi.iterations;
    res.rpi_tau = rpi.tau;
    res.rpi_mu = rpi.mu;
    if (rpi.set.rows() == 0) return finish(TubeSetStatus::kNotCertified, "RPI set: " + rpi.message);
    core::reportProgress("tube sets: Z_x from the template RPI (" + rpi.method + "), " + std::to_string(rpi.set.rows()) +
                         " rows: pruning and proof");
    // Prune redundant template rows, then certify the stored set itself.
    Z = removeRedundantRows(rpi.set, lp);
    detail::QueryMultipliers check_y;  // the LP check's multipliers, for the proof (decision 173)
    if (VectorXd scale; detail::normalisedRowScales(rpi.set, Z, scale)) {
      // Nothing pruned: the LPs on the template set itself, answered from the basis cache of the
      // policy iteration's last check, rescaled to Z's normalised rows (decision 149).
      res.rpi_worst_violation = detail::rpiViolationWithMultipliers(rpi.set, loops, wsup, lp, check_y, &scale);
    } else {
      std::vector<VectorXd> wz(N, VectorXd(Z.rows()));
      for (std::size_t i = 0; i < N; ++i)
        for (Index j = 0; j < Z.rows(); ++j) wz[i][j] = W[i].support(Z.H.row(j).transpose());
      res.rpi_worst_violation = detail::rpiViolationWithMultipliers(Z, loops, wz, lp, check_y);
    }
    res.rpi_lp_certified = rpi.certified && res.rpi_worst_violation <= 0.0;
    // 2b. Proved RPI check on the stored set (outward-rounded duals and interval closed loops); the
    // set is inflated by the smallest factor that leaves the proof a relative slack ≥ kProofSlack.
    {  // one LP sweep for Z and every inflation (decision 151)
      verified::InflatedCheck chk =
          detail::rpiCheckInflatedWith(Z, iloops, Wv, kProofSlack, {1e-5, 1e-4, 1e-3, 1e-2}, check_y);
      if (chk.inflation > 0.0) Z = core::HPolytope(Z.H, Z.h * (1.0 + chk.inflation));
      res.proof.rpi = chk.check;
      res.proof.rpi_inflation = chk.inflation;
      rpi_multipliers = std::move(chk.multipliers);
    }
    res.rpi_certified = res.proof.rpi.holds;
    res.sets.rpi = Z;
    {
      verified::VerifiedPolytope VZ(Z);
      if (!VZ.ok()) return finish(TubeSetStatus::kNotCertified, "RPI set: " + VZ.why());
      res.rpi_box = VZ.box();  // proved outer box (the tightening below uses it)
    }
    if (!res.rpi_certified)
      res.message = "Z_x not certified: " + (!res.rpi_lp_certified && !rpi.message.empty() ? rpi.message
                                             : "proved check fails (worst relative slack " + fmt(res.proof.rpi.worst_slack) +
                                                   " < " + fmt(kProofSlack) + " at " + res.proof.rpi.where + ")");

    Zn.assign(N, Z);
    for (std::size_t i = 0; i < N; ++i) res.nodes[i].tube_box = res.rpi_box;
  }

  // Ellipsoidal tube (second method, reported).
  {
    const EllipsoidTube e = ellipsoidalTube(in.nodes, W);
    res.ellipsoid_valid = e.valid;
    res.ellipsoid_rho = e.rho;
  }

  // 3. Tightening by support functions.
  res.sets.state_constraints = core::HPolytope::fromBox(in.state_error);
  core::Box Xt(in.state_error.lower, in.state_error.upper);
  for (Index j = 0; j < n; ++j) {  // ΔX ⊖ box(Z) with the proved box and a relative slack, rounded inward
    using core::Interval;
    const Interval grow(1.0 + kProofSlack);
    Xt.upper[j] = (Interval(in.state_error.upper[j]) - Interval(res.rpi_box.upper[j]) * grow).lo;   // h_Z(e_j)
    Xt.lower[j] = (Interval(in.state_error.lower[j]) - Interval(res.rpi_box.lower[j]) * grow).hi;   // + h_Z(−e_j)
  }
  res.sets.tightened_state = core::HPolytope::fromBox(Xt);
  std::vector<core::HPolytope> Xtn(N, res.sets.tightened_state);  // ΔX₋,i = ΔX ⊖ Z_i
  std::string infeasible;
  for (std::size_t i = 0; i < N && per_node; ++i) {
    const core::Box& zb = res.nodes[i].tube_box;
    core::Box Xi(in.state_error.lower, in.state_error.upper);
    for (Index j = 0; j < n; ++j) {
      using core::Interval;
      const Interval grow(1.0 + kProofSlack);
      Xi.upper[j] = (Interval(in.state_error.upper[j]) - Interval(zb.upper[j]) * grow).lo;
      Xi.lower[j] = (Interval(in.state_error.lower[j]) - Interval(zb.lower[j]) * grow).hi;
      if (!(Xi.lower[j] <= 0.0 && 0.0 <= Xi.upper[j]) && infeasible.empty())
        infeasible = "tightened state constraint " + stateName(in, j) + " at node " + std::to_string(in.nodes[i].ldi.id) +
                     " is empty or excludes 0: [" + fmt(Xi.lower[j]) + ", " + fmt(Xi.upper[j]) + "] (Z_" +
                     std::to_string(in.nodes[i].ldi.id) + " half-width " + fmt(std::max(zb.upper[j], -zb.lower[j])) +
                     " vs bounds.state_error." + stateName(in, j) + " = " + fmt(in.state_error.upper[j]) +
                     "). To move it: raise bounds.state_error." + stateName(in, j) +
                     ", shrink bounds.disturbance, or fly without tube sets (--no-sets, not certified)";
    }
    Xtn[i] = core::HPolytope::fromBox(Xi);
    res.nodes[i].tightened_state = Xtn[i];
  }
  res.sets.input_limits = in.input_limits;
  for (Index j = 0; j < n && !per_node; ++j)
    if (!(Xt.lower[j] <= 0.0 && 0.0 <= Xt.upper[j]) && infeasible.empty())
      infeasible = "tightened state constraint " + stateName(in, j) + " is empty or excludes 0: [" +
                   fmt(Xt.lower[j]) + ", " + fmt(Xt.upper[j]) + "] (tube half-width " +
                   fmt(std::max(res.rpi_box.upper[j], -res.rpi_box.lower[j])) + " vs bounds.state_error." +
                   stateName(in, j) + " = " + fmt(in.state_error.upper[j]) + "). To move it: raise bounds.state_error." +
                   stateName(in, j) + " above " + fmt(std::max(res.rpi_box.upper[j], -res.rpi_box.lower[j])) +
                   ", shrink bounds.disturbance, or fly without tube sets (--no-sets, not certified)";
  res.sets.input_tightening = VectorXd::Zero(2 * m);
  const bool have_urel = in.input_error.dim() == m;
  if (have_urel) res.sets.input_error = in.input_error;
  std::vector<core::Box> dU(N);
  for (std::size_t i = 0; i < N; ++i) {
    const MatrixXd& K = in.nodes[i].K;
    MatrixXd Dk(2 * m, n);
    Dk.topRows(m) = K;    // lower margins: h_Z(K_jᵀ) (u = ū − K e ≥ ū − h_Z(K_jᵀ))
    Dk.bottomRows(m) = -K;  // upper margins: h_Z(−K_jᵀ)
    VectorXd marg(2 * m);  // proved upper bounds of h_Z(±K_jᵀ), with the relative slack
    {
      verified::VerifiedPolytope VZ(Zn[i]);
      for (Index r = 0; r < 2 * m; ++r) {
        const core::Interval v = core::Interval(VZ.supportUpper(VectorXd(Dk.row(r).transpose()))) * core::Interval(1.0 + kProofSlack);
        marg[r] = std::max(0.0, v.hi);
      }
    }
    res.nodes[i].input_tightening = marg;
    res.sets.input_tightening = res.sets.input_tightening.cwiseMax(marg);
    const core::Box& ur = in.nodes[i].u_ref_range.dim() == m ? in.nodes[i].u_ref_range
                                                              : core::Box(in.input_limits.center(), in.input_limits.center());
    dU[i] = core::Box(in.input_limits.lower + marg.head(m) - ur.lower, in.input_limits.upper - marg.tail(m) - ur.upper);
    // The applied input must stay in ΔU_nom (W assumes it): ū ∈ ΔU_nom ⊖ K_i Z_x as well.
    if (have_urel) {
      dU[i].lower = dU[i].lower.cwiseMax(in.input_error.lower + marg.head(m));
      dU[i].upper = dU[i].upper.cwiseMin(in.input_error.upper - marg.tail(m));
    }
    res.nodes[i].input_set = dU[i];
    for (Index j = 0; j < m; ++j)
      if (!(dU[i].lower[j] <= 0.0 && 0.0 <= dU[i].upper[j]) && infeasible.empty())
        infeasible = "tightened input constraint " + inputName(in, j) + " at node " + std::to_string(in.nodes[i].ldi.id) +
                     " excludes the reference: u_ref in [" + fmt(ur.lower[j]) + ", " + fmt(ur.upper[j]) +
                     "] but U ⊖ K Z_x = [" + fmt(in.input_limits.lower[j] + marg[j]) + ", " +
                     fmt(in.input_limits.upper[j] - marg[m + j]) + "] and ΔU ⊖ K Z_x = [" +
                     fmt(Unom.lower[j] + marg[j]) + ", " + fmt(Unom.upper[j] - marg[m + j]) +
                     "] (relative). To move it: widen bounds.input_limits." + inputName(in, j) +
                     " or bounds.input_error." + inputName(in, j) + " (margin needed " +
                     fmt(std::max(marg[j], marg[m + j])) + "), shrink the tube (bounds.disturbance, "
                     "bounds.state_error), or fly without tube sets (--no-sets, not certified)";
  }
  if (!infeasible.empty()) return finish(TubeSetStatus::kInfeasible, infeasible);

  core::reportProgress("tube sets: Z_x proved " + std::string(res.rpi_certified ? "yes" : "no") + "; terminal sets");
  // 4. Terminal sets.
  std::vector<core::HPolytope> C(N);
  std::vector<std::vector<MatrixXd>> tloops(N);
  for (std::size_t i = 0; i < N; ++i) {
    const MatrixXd& K = in.nodes[i].K;
    MatrixXd H(2 * n + 2 * m, n);
    VectorXd h(2 * n + 2 * m);
    H.topRows(2 * n) = Xtn[i].H;
    h.head(2 * n) = Xtn[i].h;
    H.middleRows(2 * n, m) = -K;  // ū = −K x ≤ upper
    h.segment(2 * n, m) = dU[i].upper;
    H.bottomRows(m) = K;  // −ū ≤ −lower
    h.tail(m) = -dU[i].lower;
    C[i] = core::HPolytope(H, h);
    if (opt.terminal_all_vertices) tloops[i] = loops[i];
    else tloops[i] = {in.nodes[i].ldi.A_nominal - in.nodes[i].ldi.B_nominal * K};
  }
  // What the proofs check X_f against: every vertex loop (the QP's prediction Jacobians lie in
  // the node's polytope), or only the nominal loop under the uncertified option.
  std::vector<std::vector<verified::IMatrix>> tiloops(N);
  for (std::size_t i = 0; i < N; ++i) {
    if (opt.terminal_all_vertices) tiloops[i] = iloops[i];
    else tiloops[i] = {verified::closedLoopEnclosure(in.nodes[i].ldi.A_nominal, in.nodes[i].ldi.B_nominal, in.nodes[i].K)};
  }
  res.proof.terminal_all_vertices = opt.terminal_all_vertices;
  // The maximal sets are grown for λ-contractive loops inside (1 − δ) C(i).
  std::vector<core::HPolytope> Cs(N);
  std::vector<std::vector<MatrixXd>> cloops(N);
  for (std::size_t i = 0; i < N; ++i) {
    Cs[i] = core::HPolytope(C[i].H, C[i].h * (1.0 - kTerminalShrink));
    for (const MatrixXd& F : tloops[i]) cloops[i].push_back(F / kTerminalContraction);
  }
  MoasOptions mo;
  mo.row_cap = opt.terminal_row_cap;
  MoasResult moas;
  const bool scaled_only = opt.terminal == "scaled_tube";  // decision 160: the maximal sets not attempted
  if (scaled_only) {
    moas.message = "maximal admissible set not attempted (sets.terminal: scaled_tube) and alpha_i Z_x needs a proved Z_x";
  } else if (opt.terminal_per_node) {
    moas = graphMoas(Cs, cloops, succ, mo, lp);
  } else {  // one common set: all constraints and all closed loops, a single self-loop
    core::HPolytope Call;
    std::vector<MatrixXd> all;
    Index rows = 0;
    for (const auto& c : Cs) rows += c.rows();
    Call.H.resize(rows, n);
    Call.h.resize(rows);
    Index at = 0;
    for (std::size_t i = 0; i < N; ++i) {
      Call.H.middleRows(at, Cs[i].rows()) = Cs[i].H;
      Call.h.segment(at, Cs[i].rows()) = Cs[i].h;
      at += Cs[i].rows();
      all.insert(all.end(), cloops[i].begin(), cloops[i].end());
    }
    MoasResult one = graphMoas({Call}, {all}, {{0}}, mo, lp);
    moas = one;
    moas.sets.assign(N, one.sets.empty() ? core::HPolytope() : one.sets.front());
  }
  // The maximal set is the SPEC's choice; when it outgrows its row cap (thin constraint sets and
  // several nodes' loops multiply its rows, decision 48), a scaled copy of the certified tube is
  // an admissible invariant family too (invariant for every vertex loop, so for the QP's
  // prediction Jacobians as well).
  // Proved checks of a terminal family: invariance for the loops the QP can see (tiloops) and
  // admissibility in C(i), both with the relative slack.
  auto prove = [&](const MoasResult& r, const verified::SupportMultipliers* hint) {
    TubeSetProof::Terminal t;
    if (r.sets.size() != N) return t;
    t.invariance = verified::invarianceCheck(r.sets, tiloops, succ, kProofSlack, hint);
    t.admissible.holds = true;
    t.admissible.worst_slack = kInf;
    for (std::size_t i = 0; i < N; ++i) {
      const verified::CheckResult c = verified::containmentCheck(r.sets[i], C[i], kProofSlack);
      t.admissible.checks += c.checks;
      if (c.worst_slack < t.admissible.worst_slack) {
        t.admissible.worst_slack = c.worst_slack;
        t.admissible.where = "X_f(" + std::to_string(in.nodes[i].ldi.id) + ") " + c.where;
      }
      t.admissible.holds = t.admissible.holds && c.holds;
    }
    return t;
  };
  // The maximal set is the SPEC's choice; when it outgrows its row cap (thin constraint sets and
  // several nodes' loops multiply its rows, decision 48) or its proof fails, a scaled copy of the
  // certified tube is an admissible invariant family too (invariant for every vertex loop, so for
  // the QP's prediction Jacobians as well).
  core::reportProgress(scaled_only ? std::string("tube sets: X_f(i) = alpha_i Z_x (sets.terminal: scaled_tube); proofs of X_f")
                                   : "tube sets: maximal admissible set " +
                                         std::string(moas.converged ? "converged" : "stopped: " + moas.message) + "; proofs of X_f");
  std::vector<double> scales;
  if (moas.converged) {
    res.proof.terminal = prove(moas, nullptr);
    res.proof.terminal_method = "maximal admissible set (lambda-contractive, lambda = " + fmt(kTerminalContraction, 8) + ")";
  }
  const bool maximal_proved = moas.converged && res.proof.terminal.invariance.holds && res.proof.terminal.admissible.holds;
  // An "empty" maximal set is a numerical verdict of its LPs (the λ-contractive maximal set of
  // a constraint set around 0 always holds 0): the scaled tube is tried then too; its own proof decides.
  if (!maximal_proved && res.rpi_certified) {
    const std::string why = moas.converged ? "proof failed (invariance slack " + fmt(res.proof.terminal.invariance.worst_slack) +
                                                 ", admissibility slack " + fmt(res.proof.terminal.admissible.worst_slack) + ")"
                                           : moas.message;
    MoasResult scaled = scaledTubeTerminalSets(Zn, C, tloops, succ, lp, &scales, /*lp_check=*/false);  // proved below (decision 161)
    // X_f(i) = α_i Z_x has Z_x's rows and the loops of its proof: that proof's multipliers bound
    // its invariance queries (weak duality; decision 161) instead of a second sweep of LPs.
    const bool hint = opt.terminal_all_vertices && !rpi_multipliers.y.empty();
    const TubeSetProof::Terminal t = prove(scaled, hint ? &rpi_multipliers : nullptr);
    if (scaled.converged && ((t.invariance.holds && t.admissible.holds) || !moas.converged)) {
      moas = scaled;
      res.proof.terminal = t;
      res.proof.terminal_method = "scaled tube alpha_i Z_x";
      res.message = scaled_only ? std::string("X_f(i) = alpha_i Z_x (sets.terminal: scaled_tube; maximal admissible set not attempted)")
                                : "X_f: maximal admissible set " + why + "; X_f(i) = alpha_i Z_x instead";
    } else {
      scales.clear();
    }
  }
  const bool terminal_proved = res.proof.terminal.invariance.holds && res.proof.terminal.admissible.holds;
  bool terminal_ok = moas.converged && terminal_proved;
  bool terminal_empty = false;
  for (std::size_t i = 0; i < N; ++i) {
    NodeTubeReport& rep = res.nodes[i];
    if (i >= moas.sets.size()) break;
    rep.terminal_set = moas.sets[i];
    if (i < scales.size()) rep.terminal_scale = scales[i];
    rep.terminal_rows = static_cast<int>(rep.terminal_set.rows());
    rep.terminal_invariant = moas.converged && res.proof.terminal.invariance.holds;
    rep.terminal_worst_violation = moas.worst_violation;
    rep.terminal_nonempty = rep.terminal_set.contains(VectorXd::Zero(n), 0.0);
    if (rep.terminal_nonempty) {
      verified::VerifiedPolytope V(rep.terminal_set);
      rep.terminal_bounded = V.ok();
      if (V.ok()) rep.terminal_box = V.box();
    }
    rep.terminal_admissible = rep.terminal_nonempty && res.proof.terminal.admissible.holds;
    terminal_empty = terminal_empty || !rep.terminal_nonempty;
    terminal_ok = terminal_ok && rep.terminal_bounded && rep.terminal_admissible;
  }
  if (terminal_empty) return finish(TubeSetStatus::kInfeasible, "terminal set empty: " + moas.message);
  if (!terminal_ok)
    return finish(TubeSetStatus::kNotCertified,
                  "X_f not certified: " + (!moas.converged && !moas.message.empty() ? moas.message
                                           : "proved check fails (invariance slack " + fmt(res.proof.terminal.invariance.worst_slack) +
                                                 " at " + res.proof.terminal.invariance.where + "; admissibility slack " +
                                                 fmt(res.proof.terminal.admissible.worst_slack) + " at " +
                                                 res.proof.terminal.admissible.where + ")"));
  return finish(res.rpi_certified ? TubeSetStatus::kCertified : TubeSetStatus::kNotCertified, "");
}

void computeNodeDisturbance(const TubeSetInput& in, std::size_t i, const graph::SetOptions& opt, NodeTubeReport& rep) {
  TUBEWALK_DEMAND(i < in.nodes.size(), "computeNodeDisturbance: node index");
  const Index n = in.state_error.dim();
  const Index m = in.input_limits.dim();
  const core::Box D = in.disturbance.dim() == n ? in.disturbance : core::Box(VectorXd::Zero(n), VectorXd::Zero(n));
  const core::Box Unom = in.input_error.dim() == m ? in.input_error : core::Box(VectorXd::Zero(m), VectorXd::Zero(m));
  const TubeNodeInput& nd = in.nodes[i];
  const bool corrected = nd.ldi.correction.size() > 0;
  const core::Box zero(VectorXd::Zero(n), VectorXd::Zero(n));
  rep.id = nd.ldi.id;
  rep.disturbance_user = D;
  rep.model_mismatch_vertex = modelMismatchBox(nd.ldi, in.state_error, Unom);
  rep.model_mismatch = rep.model_mismatch_vertex;
  rep.model_mismatch_local = core::Box();
  rep.disturbance_sampled = zero;
  rep.linearisation_remainder = core::Box();
  rep.linearisation_score = rep.mean_value_score = 0.0;
  core::Box R = nd.reference_region.dim() == n ? nd.reference_region
                : nd.region.dim() == n          ? referenceRegion(nd.region, in.state_error)
                                                : core::Box();
  for (Index j = 0; j < R.dim(); ++j)  // unbounded: the map does not depend on it; the reference at 0
    if (!std::isfinite(R.lower[j]) || !std::isfinite(R.upper[j])) R.lower[j] = R.upper[j] = 0.0;
  const bool finiteR = R.dim() == n;
  // The reference obeys the plant (planned with RK4). Inputs: u_ref and the applied input within
  // ΔU_nom of the node's steady input (decision 30).
  const bool have_plant = in.design_map != nullptr && in.plant != nullptr && finiteR;
  core::Box Uref;
  if (have_plant) {
    const VectorXd uc = nd.u_ref_range.dim() == m ? nd.u_ref_range.center() : in.input_limits.center();
    Uref = core::Box((uc + Unom.lower).cwiseMax(in.input_limits.lower), (uc + Unom.upper).cwiseMin(in.input_limits.upper));
  }
  // With a plant correction the proved remainder is always used: the sampled diagnostic measures
  // the uncorrected change, which is not the quantity left in W.
  const bool sampled =
      !corrected && opt.discretization_error == "sampled" && have_plant && opt.disturbance_samples > 0;
  auto widthsOf = [&](const core::Box& b) {
    std::ostringstream w;
    for (Index j = 0; j < b.dim(); ++j) w << (j ? " " : "") << stateName(in, j) << "=" << fmt(b.upper[j] - b.lower[j], 3);
    return w.str();
  };
  auto score = [&](const core::Box& b) {  // size in ΔX units, Σ_j width_j / ΔX_j
    double t = 0.0;
    for (Index j = 0; j < n; ++j) {
      const double dx = in.state_error.upper[j] - in.state_error.lower[j];
      t += dx > 0.0 ? (b.upper[j] - b.lower[j]) / dx : 0.0;
    }
    return t;
  };
  // 1. The second-order remainder (decision 140): w = f_p(ξ+Δξ) − f_p(ξ) − J_pred(ξ)Δξ as a whole,
  //    with the prediction's own Jacobian as the polytope member.
  LinearisationRemainderInfo so_info;
  const bool try_second = have_plant && !sampled && opt.w_bound != "mean_value";
  if (try_second) {
    rep.linearisation_remainder = provedLinearisationRemainder(*in.design_map, *in.plant, R, Uref, in.state_error, Unom,
                                                               in.input_limits, opt.w_sub_boxes, &so_info,
                                                               corrected ? &nd.ldi.correction : nullptr);
    rep.linearisation_score = score(rep.linearisation_remainder);
  }
  const bool second_only = try_second && so_info.finite && opt.w_bound == "second_order";
  // 2. The mean-value pair (decisions 55, 106): change of the discretisation error ⊕ W_mm, with the
  //    mean corrected Jacobian of the segment as the member; skipped under w_bound: second_order.
  if (in.design_map != nullptr && finiteR && !second_only) {
    // With an input error box the runtime keeps ū in ΔU_nom (tightened by K Z_x), as the vertex
    // bound above assumes; without one ū ∈ U − u_ref for any u_ref ∈ U.
    const core::Box Ubar = in.input_error.dim() == m
                               ? Unom
                               : core::Box(in.input_limits.lower - in.input_limits.upper,
                                           in.input_limits.upper - in.input_limits.lower);
    rep.model_mismatch_local =
        localModelMismatchBox(*in.design_map, R, in.input_limits, in.state_error, in.input_limits, in.state_error, Ubar,
                              20000, nullptr, corrected ? &nd.ldi.correction : nullptr,
                              in.input_error.dim() == m ? &in.input_error : nullptr);
    rep.model_mismatch = core::Box(rep.model_mismatch_vertex.lower.cwiseMax(rep.model_mismatch_local.lower),
                                   rep.model_mismatch_vertex.upper.cwiseMin(rep.model_mismatch_local.upper));
  }
  rep.discretization_change = zero;
  rep.discretization_detail = "no plant given: design map taken as the plant";
  if (have_plant && !second_only) {
    DiscretizationErrorInfo info;
    rep.discretization_change = provedDiscretizationErrorChange(*in.design_map, *in.plant, R, Uref, in.state_error,
                                                                Unom, in.input_limits, opt.w_sub_boxes, &info,
                                                                corrected ? &nd.ldi.correction : nullptr);
    rep.discretization_detail =
        info.same_map ? "0: the design map is the plant map"
                      : std::string(corrected ? "remainder of the fitted plant correction (in the polytope), " : "") +
                            "interval mean-value bound over " + std::to_string(info.boxes) + " sub-boxes, " +
                            core::toString(in.design_map->discretization().method) + " x" +
                            std::to_string(in.design_map->discretization().substeps) + " vs " +
                            core::toString(in.plant->discretization().method) + " x" +
                            std::to_string(in.plant->discretization().substeps);
  }
  if (have_plant && opt.disturbance_samples > 0)
    rep.disturbance_sampled =
        sampledDiscretizationErrorChange(*in.design_map, *in.plant, R, Uref, in.state_error, Unom, in.input_limits,
                                         opt.disturbance_samples, in.seed + static_cast<unsigned>(i), in.angle_states);
  rep.w_parts.clear();
  rep.w_parts.push_back({"D (plant/model mismatch, user box)", D, BoundMethod::kAssumed, "bounds.disturbance"});
  const core::Box old_pair = rep.discretization_change + rep.model_mismatch;
  if (!second_only) rep.mean_value_score = score(old_pair);
  // 3. W = D ⊕ remainder when it is the one asked for or the smaller in ΔX units; the two boxes
  //    bound different w for different members M and cannot be intersected.
  if (try_second && so_info.finite && (second_only || rep.linearisation_score < rep.mean_value_score)) {
    std::ostringstream d;
    d << "f_plant(ξ+Δξ) − f_plant(ξ) − J_pred(ξ)Δξ: first order (fit residual at the reference) "
      << widthsOf(so_info.first_order) << ", curvature (second-order interval forward mode) "
      << widthsOf(so_info.second_order) << ", over " << so_info.boxes << " sub-boxes";
    if (second_only)
      d << " (sets.w_bound: second_order; mean-value pair not computed)";
    else
      d << "; instead of change ⊕ W_mm " << widthsOf(old_pair) << " (ΔX-scaled size " << fmt(rep.linearisation_score, 3)
        << " vs " << fmt(rep.mean_value_score, 3) << ")";
    rep.w_parts.push_back({"linearisation remainder (second order)", rep.linearisation_remainder, BoundMethod::kProved, d.str()});
  } else {
    if (sampled)
      rep.w_parts.push_back({"discretisation-error change", rep.disturbance_sampled, BoundMethod::kSampled,
                             std::to_string(opt.disturbance_samples) + " samples widened by 10 % (sets.discretization_error: sampled)"});
    else
      rep.w_parts.push_back({"discretisation-error change", rep.discretization_change, BoundMethod::kProved,
                             rep.discretization_detail});
    rep.w_parts.push_back({"W_mm (model mismatch of the prediction)", rep.model_mismatch, BoundMethod::kProved,
                           rep.model_mismatch_local.dim() > 0
                               ? "cell-vertex bound (exact over the polytope) ∩ interval local bound"
                               : "cell-vertex bound (exact over the polytope)"});
  }
  rep.effective = rep.w_parts.front().box;
  for (std::size_t k = 1; k < rep.w_parts.size(); ++k) rep.effective = rep.effective + rep.w_parts[k].box;
}

core::Box referenceRegion(const core::Box& region, const core::Box& state_error) {
  TUBEWALK_DEMAND(region.dim() == state_error.dim(), "referenceRegion: sizes");
  core::Box r(region.lower - state_error.lower, region.upper - state_error.upper);
  for (Index j = 0; j < r.dim(); ++j)
    if (!(r.lower[j] <= r.upper[j])) r.lower[j] = r.upper[j] = 0.5 * (region.lower[j] + region.upper[j]);
  return r;
}

TubeSetInput tubeSetInputFor(const graph::Problem& problem, const std::vector<NodeLdi>& ldi,
                             const std::vector<core::NodeDesign>& designs) {
  TUBEWALK_DEMAND(ldi.size() == designs.size(), "tubeSetInputFor: ldi and designs differ in size");
  TubeSetInput in;
  const Index n = problem.model->stateDim();
  const Index m = problem.model->inputDim();
  const graph::Bounds& b = problem.bounds;
  in.state_error = b.state_error.size() == n ? core::Box::symmetric(b.state_error.cwiseAbs())
                                             : core::Box(VectorXd::Zero(n), VectorXd::Zero(n));
  in.input_error = b.input_error.size() == m ? core::Box::symmetric(b.input_error.cwiseAbs())
                                             : core::Box(VectorXd::Zero(m), VectorXd::Zero(m));
  in.input_limits = b.input_limits;
  in.disturbance = b.disturbance;
  for (const auto& s : problem.model->states()) in.angle_states.push_back(s.angle);
  in.state_names = problem.model->stateNames();
  in.input_names = problem.model->inputNames();
  for (std::size_t k = 0; k < ldi.size(); ++k) {
    TubeNodeInput nd;
    nd.ldi = ldi[k];
    nd.K = designs[k].K;
    nd.P = designs[k].P;
    nd.successors = designs[k].successors;
    if (nd.successors.empty() && problem.graph.hasNode(designs[k].id))
      nd.successors = problem.graph.successors(designs[k].id);
    const VectorXd u = designs[k].u_center.size() == m ? designs[k].u_center : in.input_limits.center();
    nd.u_ref_range = core::Box(u, u);
    nd.region = designs[k].region;
    nd.input_region = designs[k].input_region;
    if (problem.graph.hasNode(designs[k].id)) {
      const graph::Node& gn = problem.graph.node(designs[k].id);
      if (nd.region.dim() != n) nd.region = gn.region;
      if (nd.input_region.dim() != m) nd.input_region = gn.input_region;
    }
    in.nodes.push_back(std::move(nd));
  }
  return in;
}

core::DiscreteModel makePlantFor(const graph::Problem& problem) {
  // The simulation plant of runtime::Plant and the CLI by default: RK4 with 10 sub-steps. A
  // problem discretised with RK4 and at least as many sub-steps is its own plant (decision 55).
  constexpr int kPlantSubsteps = 10;
  if (problem.discretization.method == core::DiscretizationMethod::kRk4 && problem.discretization.substeps >= kPlantSubsteps)
    return core::DiscreteModel(problem.model, problem.discretization);
  core::Discretization d = problem.discretization;
  d.method = core::DiscretizationMethod::kRk4;
  d.substeps = kPlantSubsteps;
  return core::DiscreteModel(problem.model, d);
}

void applyTubeSets(const TubeSetResult& r, core::DesignArtifact& artifact) {
  artifact.sets = r.sets;
  for (const NodeTubeReport& rep : r.nodes)
    for (core::NodeDesign& nd : artifact.nodes)
      if (nd.id == rep.id) {
        nd.disturbance = rep.effective;
        nd.disturbance_parts.clear();
        for (const WPart& w : rep.w_parts) nd.disturbance_parts.push_back({w.name, w.box, toString(w.method)});
        nd.terminal_set = rep.terminal_set;
        nd.input_tightening = rep.input_tightening;
        nd.tube_offsets = r.sets.tube == "per_node" ? rep.tube.h : VectorXd();
        nd.tightened_state = r.sets.tube == "per_node" ? rep.tightened_state : core::HPolytope();
      }
}

std::string summarizeTubeSets(const TubeSetResult& r, const std::vector<std::string>& names) {
  std::ostringstream s;
  auto widths = [&](const core::Box& b) {
    std::ostringstream w;
    for (Index i = 0; i < b.dim(); ++i)
      w << (i ? " " : "") << nameOf(names, i, "x") << "=" << fmt(b.upper[i] - b.lower[i], 3);
    return w.str();
  };
  s << "tube sets: " << toString(r.status) << " (" << fmt(r.seconds, 3) << " s)";
  if (!r.message.empty()) s << ": " << r.message;
  s << "\n";
  for (const NodeTubeReport& n : r.nodes) {
    s << "  node " << n.id << ": W widths " << widths(n.effective);
    if (n.rpi_lower_ratio > 0.0) s << "; own-loop minimal-RPI bound / dX " << fmt(n.rpi_lower_ratio, 3);
    s << "\n";
    s << "          W_mm " << widths(n.model_mismatch) << " (cell vertices " << widths(n.model_mismatch_vertex);
    if (n.model_mismatch_local.dim() > 0) s << "; local " << widths(n.model_mismatch_local);
    s << ")\n";
    for (const WPart& w : n.w_parts) {
      std::string method = toString(w.method);
      std::transform(method.begin(), method.end(), method.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
      s << "          W part [" << method << "] " << w.name << ": " << widths(w.box) << " (" << w.detail << ")\n";
    }
    if (n.disturbance_sampled.dim() > 0 && n.disturbance_sampled.upper.size() > 0 &&
        (n.disturbance_sampled.upper.cwiseAbs().maxCoeff() > 0.0 || n.disturbance_sampled.lower.cwiseAbs().maxCoeff() > 0.0))
      s << "          (diagnostic) sampled discretisation-error change " << widths(n.disturbance_sampled) << "\n";
  }
  s << "  minimal-RPI lower bound / dX bound (worst coordinate): " << fmt(r.rpi_lower_bound, 3);
  if (r.rpi_lower_support.size() > 0) {
    s << "; half-widths";
    for (Index j = 0; j < r.rpi_lower_support.size(); ++j) s << " " << nameOf(names, j, "x") << "=" << fmt(r.rpi_lower_support[j], 3);
  }
  s << "\n";
  if (r.sets.rpi.rows() > 0)
    s << "  Z_x: " << r.sets.rpi.rows() << " rows, " << r.rpi_iterations << " iterations, mu = " << fmt(r.rpi_mu, 3)
    << ", LP check max(F(c)-c) = " << fmt(r.rpi_worst_violation, 3) << "; proved check: worst relative slack "
    << fmt(r.proof.rpi.worst_slack, 3) << " over " << r.proof.rpi.checks << " rows (inflated by " << fmt(r.proof.rpi_inflation, 3)
    << ")" << (r.rpi_certified ? " (RPI proved)" : " (NOT proved)")
      << "\n       widths " << widths(r.rpi_box) << "\n";
  if (r.sets.tube == "per_node") {
    s << "  per-node tubes (Z_i = {H e <= c_i}, same " << r.sets.rpi.rows() << " rows; the Z_x line above is their envelope):\n";
    for (const NodeTubeReport& n : r.nodes) {
      s << "    Z_" << n.id << ": widths " << widths(n.tube_box) << "; minimal-RPI bound / dX " << fmt(n.rpi_lower_ratio, 3);
      if (n.tightened_state.rows() > 0) {
        const Index k = n.tightened_state.dim();
        s << "\n          dX-(" << n.id << "): widths " << widths(core::Box(-n.tightened_state.h.tail(k), n.tightened_state.h.head(k)));
      }
      s << "\n";
    }
  }
  if (r.ellipsoid_valid) s << "  ellipsoidal tube: rho = " << fmt(r.ellipsoid_rho, 4) << "\n";
  if (r.sets.tightened_state.rows() > 0) {
    const Index n = r.sets.tightened_state.dim();
    core::Box t(-r.sets.tightened_state.h.tail(n), r.sets.tightened_state.h.head(n));
    s << "  dX-: widths " << widths(t) << "\n";
  }
  if (r.sets.input_tightening.size() > 0) {
    const Index m = r.sets.input_tightening.size() / 2;
    s << "  dU- margins (max over nodes) lower/upper:";
    for (Index j = 0; j < m; ++j)
      s << " u" << j << " " << fmt(r.sets.input_tightening[j], 3) << "/" << fmt(r.sets.input_tightening[m + j], 3);
    s << "\n";
  }
  for (const NodeTubeReport& n : r.nodes) {
    if (n.terminal_rows == 0 && !n.terminal_nonempty) continue;
    s << "  X_f(" << n.id << "): " << n.terminal_rows << " rows";
    if (n.terminal_scale > 0.0) s << " (" << fmt(n.terminal_scale, 4) << " Z_x)";
    s << ", invariant " << (n.terminal_invariant ? "yes" : "NO")
      << " for " << (r.proof.terminal_all_vertices ? "every vertex loop" : "the NOMINAL loop only (not certified)")
      << " (proved slack " << fmt(r.proof.terminal.invariance.worst_slack, 3) << "), admissible " << (n.terminal_admissible ? "yes" : "NO")
      << ", bounded " << (n.terminal_bounded ? "yes" : "NO");
    if (n.terminal_bounded) s << "\n          widths " << widths(n.terminal_box);
    s << "\n";
  }
  return s.str();
}

}  // namespace tubewalk::design
