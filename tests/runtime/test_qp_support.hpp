#pragma once
/// @file test_qp_support.hpp
/// Seeded random stage QPs (feasible by construction) and an independent KKT checker for the
/// QP solver tests. The checker recomputes every residual from the problem data, the primal
/// point and the multipliers with plain dense Eigen code in double.
#include <tubewalk/runtime/qp_solver.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace tubewalk::test {

using runtime::StartKind;
using runtime::TerminalKind;

/// Dynamic double QP, the common currency of the tests.
using DynQp = runtime::StageQp<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
using DynSolution =
    runtime::StageQpSolution<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;

struct RandomQpOptions {
  int nx = 6, nu = 2, horizon = 6;
  int start_rows = 20;          ///< rows of the start polytope (0: free start)
  bool fixed_start = false;
  TerminalKind terminal = TerminalKind::kNone;
  int terminal_rows = 8;
  double infinite_bound_probability = 0.2;
  double tightness = 0.3;       ///< bound margin around the feasible trajectory (small: many active)
};

/// The generator options of the seeded random-QP suites (test_qp.cpp, test_qp_ipopt.cpp: same
/// seeds, same problems): every fifth a fixed start, terminal none / polytope / soft by seed mod 3,
/// a quarter with mostly inactive bounds.
inline RandomQpOptions seededQpOptions(unsigned seed, int nx, int nu, int N, int start_rows) {
  RandomQpOptions o;
  o.nx = nx;
  o.nu = nu;
  o.horizon = N;
  o.start_rows = start_rows;
  o.fixed_start = seed % 5 == 4;
  o.terminal = seed % 3 == 0 ? TerminalKind::kNone : (seed % 3 == 1 ? TerminalKind::kPolytope : TerminalKind::kSoftEquality);
  o.terminal_rows = 8;
  o.tightness = (seed % 4 == 0) ? 2.0 : 0.3;
  return o;
}

/// Solver settings of those suites: KKT tolerance 1e-9 (to meet the 1e-8 acceptance), 60 iterations.
inline runtime::QpSettings tightQpSettings() {
  runtime::QpSettings s;
  s.tolerance = 1e-9;
  s.max_iterations = 60;
  return s;
}

/// A strictly convex QP (L, R, P ≻ 0) with a known feasible point: a random trajectory is drawn,
/// then bounds, start polytope and terminal polytope are placed around it with random margins,
/// so that many constraints are active at the optimum while the problem stays feasible.
inline DynQp randomQp(const RandomQpOptions& o, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = o.nx, m = o.nu, N = o.horizon;
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = nd(rng);
    return M;
  };
  auto spd = [&](int k, double floor) {
    const Eigen::MatrixXd M = randn(k, k);
    return Eigen::MatrixXd(M * M.transpose() / k + floor * Eigen::MatrixXd::Identity(k, k));
  };
  DynQp qp;
  qp.resize({n, m, N, std::max(o.start_rows, 1), std::max(o.terminal_rows, 1)});
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, N + 1), u(m, N);
  x.col(0) = randn(n, 1);
  for (int i = 0; i < N; ++i) {
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(n, n)).householderQ();
    qp.A[i] = (0.7 + 0.4 * ud(rng)) * Q + 0.1 * randn(n, n);
    qp.B[i] = randn(n, m) / std::sqrt(double(n));
    qp.c[i] = 0.05 * randn(n, 1);
    qp.L[i] = spd(n, 0.1);
    qp.R[i] = spd(m, 0.1);
    qp.q[i] = 0.3 * randn(n, 1);
    qp.r[i] = 0.3 * randn(m, 1);
    u.col(i) = randn(m, 1);
    x.col(i + 1) = qp.A[i] * x.col(i) + qp.B[i] * u.col(i) + qp.c[i];
  }
  qp.P = spd(n, 0.5);
  qp.p = 0.3 * randn(n, 1);
  const double inf = std::numeric_limits<double>::infinity();
  auto margin = [&] { return o.tightness * ud(rng); };
  for (int i = 0; i <= N; ++i)
    for (int k = 0; k < n; ++k) {
      qp.xlo[i](k) = ud(rng) < o.infinite_bound_probability ? -inf : x(k, i) - margin();
      qp.xhi[i](k) = ud(rng) < o.infinite_bound_probability ? inf : x(k, i) + margin();
    }
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < m; ++k) {
      qp.ulo[i](k) = ud(rng) < o.infinite_bound_probability ? -inf : u(k, i) - margin();
      qp.uhi[i](k) = ud(rng) < o.infinite_bound_probability ? inf : u(k, i) + margin();
    }
  if (o.fixed_start) {
    qp.start = StartKind::kFixed;
    qp.x0_fixed = x.col(0);
  } else {
    qp.start = StartKind::kPolytope;
    qp.n_start = o.start_rows;
    qp.e0 = x.col(0) + 0.3 * randn(n, 1);
    for (int r = 0; r < o.start_rows; ++r) {
      Eigen::VectorXd h = randn(n, 1);
      h /= h.norm();
      qp.H0.row(r) = h.transpose() * (1.0 + 10.0 * ud(rng));
      qp.h0(r) = qp.H0.row(r).dot(x.col(0) - qp.e0) + 0.2 * ud(rng);
    }
  }
  qp.terminal = o.terminal;
  if (o.terminal == TerminalKind::kPolytope) {
    qp.n_terminal = o.terminal_rows;
    for (int r = 0; r < o.terminal_rows; ++r) {
      Eigen::VectorXd h = randn(n, 1);
      h /= h.norm();
      qp.Hf.row(r) = h.transpose();
      qp.hf(r) = h.dot(x.col(N)) + 0.2 * ud(rng);
    }
  } else if (o.terminal == TerminalKind::kSoftEquality) {
    for (int k = 0; k < n; ++k) {
      qp.zl(k) = 2.0 * ud(rng);
      qp.zq(k) = 5.0 * ud(rng);
    }
  }
  return qp;
}

/// Copies any StageQp into another layout/scalar (e.g. dynamic double → fixed float).
template <class To, class From>
To convertQp(const From& a) {
  using S = typename To::Scalar;
  To b;
  runtime::QpDims d = a.dims;
  if constexpr (To::kNc0 != Eigen::Dynamic) d.start_capacity = To::kNc0;
  if constexpr (To::kNcf != Eigen::Dynamic) d.terminal_capacity = To::kNcf;
  b.resize(d);
  const int N = a.dims.horizon;
  for (int i = 0; i < N; ++i) {
    b.A[i] = a.A[i].template cast<S>();
    b.B[i] = a.B[i].template cast<S>();
    b.c[i] = a.c[i].template cast<S>();
    b.L[i] = a.L[i].template cast<S>();
    b.R[i] = a.R[i].template cast<S>();
    b.q[i] = a.q[i].template cast<S>();
    b.r[i] = a.r[i].template cast<S>();
    b.ulo[i] = a.ulo[i].template cast<S>();
    b.uhi[i] = a.uhi[i].template cast<S>();
  }
  for (int i = 0; i <= N; ++i) {
    b.xlo[i] = a.xlo[i].template cast<S>();
    b.xhi[i] = a.xhi[i].template cast<S>();
  }
  b.P = a.P.template cast<S>();
  b.p = a.p.template cast<S>();
  b.start = a.start;
  b.x0_fixed = a.x0_fixed.template cast<S>();
  b.n_start = a.n_start;
  b.H0.topRows(a.n_start) = a.H0.topRows(a.n_start).template cast<S>();
  b.h0.head(a.n_start) = a.h0.head(a.n_start).template cast<S>();
  b.e0 = a.e0.template cast<S>();
  b.terminal = a.terminal;
  b.n_terminal = a.n_terminal;
  b.Hf.topRows(a.n_terminal) = a.Hf.topRows(a.n_terminal).template cast<S>();
  b.hf.head(a.n_terminal) = a.hf.head(a.n_terminal).template cast<S>();
  b.zl = a.zl.template cast<S>();
  b.zq = a.zq.template cast<S>();
  return b;
}

/// Copies a solution into the dynamic double layout.
template <class Sol>
DynSolution convertSolution(const Sol& s, const runtime::QpDims& d) {
  DynSolution o;
  o.resize(d);
  for (int i = 0; i <= d.horizon; ++i) {
    o.x[i] = s.x[i].template cast<double>();
    o.lam_xlo[i] = s.lam_xlo[i].template cast<double>();
    o.lam_xhi[i] = s.lam_xhi[i].template cast<double>();
  }
  for (int i = 0; i < d.horizon; ++i) {
    o.u[i] = s.u[i].template cast<double>();
    o.nu[i] = s.nu[i].template cast<double>();
    o.lam_ulo[i] = s.lam_ulo[i].template cast<double>();
    o.lam_uhi[i] = s.lam_uhi[i].template cast<double>();
  }
  o.lam_start.head(d.start_capacity) = s.lam_start.head(d.start_capacity).template cast<double>();
  o.lam_terminal.head(d.terminal_capacity) = s.lam_terminal.head(d.terminal_capacity).template cast<double>();
  o.lam_soft_pos = s.lam_soft_pos.template cast<double>();
  o.lam_soft_neg = s.lam_soft_neg.template cast<double>();
  o.t = s.t.template cast<double>();
  return o;
}

/// KKT residuals of (qp, s), each an ∞-norm.
struct KktReport {
  double stationarity = 0, dynamics = 0, infeasibility = 0, dual_sign = 0, complementarity = 0;
  [[nodiscard]] double worst() const {
    return std::max({stationarity, dynamics, infeasibility, dual_sign, complementarity});
  }
};

inline double objective(const DynQp& qp, const DynSolution& s) {
  double J = 0;
  for (int i = 0; i < qp.dims.horizon; ++i)
    J += s.x[i].dot(qp.L[i] * s.x[i]) + s.u[i].dot(qp.R[i] * s.u[i]) + qp.q[i].dot(s.x[i]) + qp.r[i].dot(s.u[i]);
  const auto& xN = s.x[qp.dims.horizon];
  J += xN.dot(qp.P * xN) + qp.p.dot(xN);
  if (qp.terminal == TerminalKind::kSoftEquality) J += qp.zl.dot(xN.cwiseAbs()) + 0.5 * qp.zq.dot(xN.cwiseAbs2());
  return J;
}

inline KktReport checkKkt(const DynQp& qp, const DynSolution& s) {
  KktReport k;
  const int N = qp.dims.horizon;
  const bool fixed = qp.start == StartKind::kFixed;
  const bool soft = qp.terminal == TerminalKind::kSoftEquality;
  auto upd = [](double& a, double b) { a = std::max(a, std::abs(b)); };
  auto comp = [&](double lam, double v, bool finite) {
    if (!finite) {
      upd(k.complementarity, lam);
      return;
    }
    upd(k.dual_sign, std::min(lam, 0.0));
    upd(k.infeasibility, std::min(v, 0.0));
    upd(k.complementarity, lam * v);
  };
  for (int i = 0; i <= N; ++i) {
    Eigen::VectorXd g = (i < N ? 2.0 * qp.L[i] * s.x[i] + qp.q[i] : 2.0 * qp.P * s.x[i] + qp.p);
    if (i == N && soft) g += qp.zq.cwiseProduct(s.x[i]) + s.lam_soft_pos - s.lam_soft_neg;
    g += -s.lam_xlo[i] + s.lam_xhi[i];
    if (i > 0) g += s.nu[i - 1];
    if (i < N) g -= qp.A[i].transpose() * s.nu[i];
    if (i == 0 && !fixed)
      for (int r = 0; r < qp.n_start; ++r) g += s.lam_start(r) * qp.H0.row(r).transpose();
    if (i == N && qp.terminal == TerminalKind::kPolytope)
      for (int r = 0; r < qp.n_terminal; ++r) g += s.lam_terminal(r) * qp.Hf.row(r).transpose();
    if (!(i == 0 && fixed)) upd(k.stationarity, g.cwiseAbs().maxCoeff());
    const bool bounds_used = !(i == 0 && fixed);
    for (int j = 0; j < qp.dims.nx; ++j) {
      if (!bounds_used) continue;
      comp(s.lam_xlo[i](j), s.x[i](j) - qp.xlo[i](j), std::isfinite(qp.xlo[i](j)));
      comp(s.lam_xhi[i](j), qp.xhi[i](j) - s.x[i](j), std::isfinite(qp.xhi[i](j)));
    }
  }
  for (int i = 0; i < N; ++i) {
    Eigen::VectorXd g = 2.0 * qp.R[i] * s.u[i] + qp.r[i] - s.lam_ulo[i] + s.lam_uhi[i] - qp.B[i].transpose() * s.nu[i];
    upd(k.stationarity, g.cwiseAbs().maxCoeff());
    for (int j = 0; j < qp.dims.nu; ++j) {
      comp(s.lam_ulo[i](j), s.u[i](j) - qp.ulo[i](j), std::isfinite(qp.ulo[i](j)));
      comp(s.lam_uhi[i](j), qp.uhi[i](j) - s.u[i](j), std::isfinite(qp.uhi[i](j)));
    }
    const Eigen::VectorXd x0 = (i == 0 && fixed) ? Eigen::VectorXd(qp.x0_fixed) : Eigen::VectorXd(s.x[i]);
    upd(k.dynamics, (s.x[i + 1] - qp.A[i] * x0 - qp.B[i] * s.u[i] - qp.c[i]).cwiseAbs().maxCoeff());
  }
  if (fixed) upd(k.dynamics, (s.x[0] - qp.x0_fixed).cwiseAbs().maxCoeff());
  if (!fixed)
    for (int r = 0; r < qp.n_start; ++r) comp(s.lam_start(r), qp.h0(r) - qp.H0.row(r).dot(s.x[0] - qp.e0), true);
  if (qp.terminal == TerminalKind::kPolytope)
    for (int r = 0; r < qp.n_terminal; ++r) comp(s.lam_terminal(r), qp.hf(r) - qp.Hf.row(r).dot(s.x[N]), true);
  if (soft) {
    for (int j = 0; j < qp.dims.nx; ++j) {
      upd(k.stationarity, qp.zl(j) - s.lam_soft_pos(j) - s.lam_soft_neg(j));
      comp(s.lam_soft_pos(j), s.t(j) - s.x[N](j), true);
      comp(s.lam_soft_neg(j), s.t(j) + s.x[N](j), true);
    }
  }
  return k;
}

}  // namespace tubewalk::test
