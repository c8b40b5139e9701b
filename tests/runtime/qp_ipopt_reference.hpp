#pragma once
/// @file qp_ipopt_reference.hpp
/// Test-only independent reference: a runtime::SparseQp (docs/qp-format.md) solved by Ipopt as a
/// TNLP with constant Hessian and constant Jacobians. Ipopt is not thread-safe: the tests call it
/// from one thread only. Bound relaxation is switched off (Ipopt's default relaxes every bound by
/// 1e-8 relative, which alone would move active constraints by more than the comparison allows).
#include <tubewalk/runtime/qp.hpp>

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <limits>
#include <vector>

namespace tubewalk::test {

struct IpoptQpResult {
  bool solved = false;  ///< Ipopt returned Solve_Succeeded
  int status = 0;       ///< Ipopt::ApplicationReturnStatus
  std::vector<double> z;
  double objective = 0;
};

namespace detail {

/// min ½zᵀHz + gᵀz, constraints c(z) = [A_eq z; G z] with bounds [b_eq, b_eq] and [−∞, h].
class SparseQpNlp : public Ipopt::TNLP {
 public:
  explicit SparseQpNlp(const runtime::SparseQp& qp) : qp_(qp) {}
  [[nodiscard]] const std::vector<double>& solution() const { return z_; }
  [[nodiscard]] double objectiveValue() const { return obj_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = qp_.n_vars;
    m = qp_.n_eq + qp_.n_ineq;
    nnz_jac = static_cast<Ipopt::Index>(qp_.A_eq.size() + qp_.G.size());
    nnz_h = static_cast<Ipopt::Index>(qp_.H.size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    const double big = 1e20;  // Ipopt's nlp_lower/upper_bound_inf
    for (Ipopt::Index j = 0; j < n; ++j) {
      const auto k = static_cast<std::size_t>(j);
      xl[j] = std::isfinite(qp_.lb[k]) ? qp_.lb[k] : -big;
      xu[j] = std::isfinite(qp_.ub[k]) ? qp_.ub[k] : big;
    }
    for (Ipopt::Index r = 0; r < m; ++r) {
      if (r < qp_.n_eq) {
        gl[r] = gu[r] = qp_.b_eq[static_cast<std::size_t>(r)];
      } else {
        gl[r] = -big;
        gu[r] = qp_.h[static_cast<std::size_t>(r - qp_.n_eq)];
      }
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (init_z || init_lambda || !init_x) return false;
    std::fill(x, x + n, 0.0);
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = 0;
    for (Ipopt::Index j = 0; j < n; ++j) f += qp_.g[static_cast<std::size_t>(j)] * x[j];
    for (const auto& t : qp_.H) f += (t.row == t.col ? 0.5 : 1.0) * t.value * x[t.row] * x[t.col];
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    for (Ipopt::Index j = 0; j < n; ++j) grad[j] = qp_.g[static_cast<std::size_t>(j)];
    for (const auto& t : qp_.H) {
      grad[t.row] += t.value * x[t.col];
      if (t.row != t.col) grad[t.col] += t.value * x[t.row];
    }
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    std::fill(g, g + m, 0.0);
    for (const auto& t : qp_.A_eq) g[t.row] += t.value * x[t.col];
    for (const auto& t : qp_.G) g[qp_.n_eq + t.row] += t.value * x[t.col];
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* irow,
                  Ipopt::Index* jcol, Ipopt::Number* values) override {
    std::size_t k = 0;
    for (const auto* block : {&qp_.A_eq, &qp_.G}) {
      const int off = block == &qp_.A_eq ? 0 : qp_.n_eq;
      for (const auto& t : *block) {
        if (values == nullptr) {
          irow[k] = off + t.row;
          jcol[k] = t.col;
        } else {
          values[k] = t.value;
        }
        ++k;
      }
    }
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* irow, Ipopt::Index* jcol, Ipopt::Number* values) override {
    for (std::size_t k = 0; k < qp_.H.size(); ++k) {
      if (values == nullptr) {
        irow[k] = qp_.H[k].row;
        jcol[k] = qp_.H[k].col;
      } else {
        values[k] = obj_factor * qp_.H[k].value;
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number obj_value, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    z_.assign(x, x + n);
    obj_ = obj_value;
  }

 private:
  const runtime::SparseQp& qp_;
  std::vector<double> z_;
  double obj_ = 0;
};

}  // namespace detail

/// Solves `qp` with Ipopt (MUMPS) to tolerance `tol`, silently. Call from one thread only.
inline IpoptQpResult solveWithIpopt(const runtime::SparseQp& qp, double tol = 1e-11) {
  Ipopt::SmartPtr<detail::SparseQpNlp> nlp = new detail::SparseQpNlp(qp);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false, false);
  auto& opt = *app->Options();
  opt.SetStringValue("sb", "yes");
  opt.SetIntegerValue("print_level", 0);
  opt.SetStringValue("hessian_constant", "yes");
  opt.SetStringValue("jac_c_constant", "yes");
  opt.SetStringValue("jac_d_constant", "yes");
  opt.SetStringValue("mehrotra_algorithm", "yes");  // the recommended setting for convex QPs
  opt.SetNumericValue("tol", tol);
  opt.SetNumericValue("bound_relax_factor", 0.0);
  opt.SetIntegerValue("max_iter", 500);
  IpoptQpResult out;
  if (app->Initialize() != Ipopt::Solve_Succeeded) return out;
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  out.status = static_cast<int>(st);
  out.solved = st == Ipopt::Solve_Succeeded;
  out.z = nlp->solution();
  out.objective = nlp->objectiveValue();
  return out;
}

}  // namespace tubewalk::test
