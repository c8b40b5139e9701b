#include "set_lp.hpp"

#include <glpk.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/budget.hpp"
#include "vertex_lp.hpp"

namespace tubewalk::design {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

GrowingPolytope::GrowingPolytope(Index n, double rhs_scale) : n_(n), scale_(rhs_scale) {
  TUBEWALK_DEMAND(n > 0 && rhs_scale > 0.0 && std::isfinite(rhs_scale), "GrowingPolytope: dimension and scale");
  glp_term_out(GLP_OFF);
  prob_ = glp_create_prob();
  glp_set_obj_dir(prob_, GLP_MAX);
  glp_add_cols(prob_, static_cast<int>(n));
  for (int j = 1; j <= static_cast<int>(n); ++j) glp_set_col_bnds(prob_, j, GLP_FR, 0.0, 0.0);
}

GrowingPolytope::~GrowingPolytope() {
  if (prob_ != nullptr) glp_delete_prob(prob_);
}

GrowingPolytope::GrowingPolytope(GrowingPolytope&& o) noexcept
    : n_(o.n_), scale_(o.scale_), active_(o.active_), solves_(o.solves_), prob_(o.prob_), f_(std::move(o.f_)),
      g_(std::move(o.g_)), alive_(std::move(o.alive_)), basis_(std::move(o.basis_)), warm_solves_(o.warm_solves_) {
  o.prob_ = nullptr;
}

GrowingPolytope& GrowingPolytope::operator=(GrowingPolytope&& o) noexcept {
  if (this != &o) {
    if (prob_ != nullptr) glp_delete_prob(prob_);
    n_ = o.n_;
    scale_ = o.scale_;
    active_ = o.active_;
    solves_ = o.solves_;
    prob_ = o.prob_;
    f_ = std::move(o.f_);
    g_ = std::move(o.g_);
    alive_ = std::move(o.alive_);
    dense_valid_ = false;
    basis_ = std::move(o.basis_);
    warm_solves_ = o.warm_solves_;
    o.prob_ = nullptr;
  }
  return *this;
}

void GrowingPolytope::loadRow(int row, const VectorXd& f, double g) {
  glp_set_row_bnds(prob_, row, GLP_UP, 0.0, g / scale_);
  std::vector<int> ind(1, 0);
  std::vector<double> val(1, 0.0);
  for (Index j = 0; j < n_; ++j)
    if (f[j] != 0.0) {
      ind.push_back(static_cast<int>(j) + 1);
      val.push_back(f[j]);
    }
  glp_set_mat_row(prob_, row, static_cast<int>(ind.size()) - 1, ind.data(), val.data());
}

int GrowingPolytope::addRow(const VectorXd& f, double g) {
  TUBEWALK_DEMAND(f.size() == n_, "GrowingPolytope::addRow: size");
  loadRow(glp_add_rows(prob_, 1), f, g);
  f_.push_back(f);
  g_.push_back(g);
  alive_.push_back(true);
  ++active_;
  dense_valid_ = false;  // appended: the basis handles stay valid
  return static_cast<int>(f_.size()) - 1;
}

void GrowingPolytope::setRow(int k, const VectorXd& f, double g) {
  TUBEWALK_DEMAND(k >= 0 && k < handles() && f.size() == n_, "GrowingPolytope::setRow: handle or size");
  const std::size_t q = static_cast<std::size_t>(k);
  if (!alive_[q]) {
    alive_[q] = true;
    ++active_;
  }
  loadRow(k + 1, f, g);
  f_[q] = f;
  g_[q] = g;
  dense_valid_ = false;
  basis_.clear();
}

double GrowingPolytope::solve(const VectorXd& c, VectorXd* x) {
  TUBEWALK_DEMAND(c.size() == n_, "GrowingPolytope::maximize: size");
  if (active_ == 0) return c.isZero(0.0) ? 0.0 : kInf;
  core::checkBudget("an LP of the tube sets");  // the active time budget (core/budget.hpp)
  for (int j = 1; j <= static_cast<int>(n_); ++j) glp_set_obj_coef(prob_, j, c[j - 1]);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  // GLPK has no iteration limit by default; on the thin, degenerate sets of a multi-node growth one
  // call was seen to run for minutes (decision 108). A limit makes it an LP error (NaN) instead.
  parm.it_lim = 2000 + 20 * static_cast<int>(active_);
  ++solves_;
  int rc = glp_simplex(prob_, &parm);
  if (rc != 0) {  // bad or singular basis: standard basis, then an advanced basis with dual simplex
    glp_std_basis(prob_);
    rc = glp_simplex(prob_, &parm);
    if (rc != 0) {
      glp_adv_basis(prob_, 0);
      parm.meth = GLP_DUALP;
      rc = glp_simplex(prob_, &parm);
    }
  }
  if (rc != 0) {
    glp_std_basis(prob_);
    return std::numeric_limits<double>::quiet_NaN();
  }
  double v = std::numeric_limits<double>::quiet_NaN();
  switch (glp_get_status(prob_)) {
    case GLP_OPT:
      v = glp_get_obj_val(prob_) * scale_;
      if (x != nullptr) {
        x->resize(n_);
        for (int j = 1; j <= static_cast<int>(n_); ++j) (*x)[j - 1] = glp_get_col_prim(prob_, j) * scale_;
      }
      break;
    case GLP_UNBND: v = kInf; break;
    case GLP_NOFEAS: v = -kInf; break;
    default:
      if (glp_get_prim_stat(prob_) == GLP_NOFEAS) v = -kInf;
      else if (glp_get_dual_stat(prob_) == GLP_NOFEAS) v = kInf;
      break;
  }
  if (!std::isfinite(v)) glp_std_basis(prob_);  // do not warm start from a ray or a phase-1 basis
  return v;
}

double GrowingPolytope::maximize(const VectorXd& c, VectorXd* x) {
  TUBEWALK_DEMAND(c.size() == n_, "GrowingPolytope::maximize: size");
  // Warm path: primal simplex steps from the last optimal vertex (the rows are fixed between most
  // queries, only c changes); any failure of the steps goes to GLPK, whose vertex basis is kept.
  if (static_cast<Index>(basis_.size()) == n_ && active_ >= n_) {
    if (!dense_valid_) {
      A_.resize(active_, n_);
      b_.resize(active_);
      dense_handle_.clear();
      Index r = 0;
      for (std::size_t q = 0; q < f_.size(); ++q)
        if (alive_[q]) {
          A_.row(r) = f_[q].transpose();
          b_[r] = g_[q];
          dense_handle_.push_back(static_cast<int>(q));
          ++r;
        }
      dense_valid_ = true;
    }
    std::vector<int> rows;
    rows.reserve(basis_.size());
    for (int h : basis_) {
      const auto it = std::lower_bound(dense_handle_.begin(), dense_handle_.end(), h);
      if (it == dense_handle_.end() || *it != h) break;
      rows.push_back(static_cast<int>(it - dense_handle_.begin()));
    }
    if (static_cast<Index>(rows.size()) == n_) {
      core::checkBudget("an LP of the tube sets");
      VectorXd xs, lambda;
      const double ptol = 1e-10 * scale_;
      if (detail::primalSimplex(A_, b_, c, rows, ptol, 1e-12 * (1.0 + c.lpNorm<Eigen::Infinity>()), 50, xs, lambda)) {
        ++solves_;
        ++warm_solves_;
        for (std::size_t i = 0; i < rows.size(); ++i) basis_[i] = dense_handle_[static_cast<std::size_t>(rows[i])];
        if (x != nullptr) *x = xs;
        return c.dot(xs);
      }
    }
  }
  const double v = solve(c, x);
  basis_.clear();
  if (std::isfinite(v)) {  // keep GLPK's basis when it is a vertex of the set (every column basic)
    bool vertex = true;
    for (int j = 1; j <= static_cast<int>(n_) && vertex; ++j) vertex = glp_get_col_stat(prob_, j) == GLP_BS;
    if (vertex) {
      for (int k = 0; k < handles(); ++k)
        if (alive_[static_cast<std::size_t>(k)] && glp_get_row_stat(prob_, k + 1) != GLP_BS) basis_.push_back(k);
      if (static_cast<Index>(basis_.size()) != n_) basis_.clear();
    }
  }
  return v;
}

double GrowingPolytope::maximizeRelaxed(int k, double relax) {
  TUBEWALK_DEMAND(k >= 0 && k < handles() && alive_[static_cast<std::size_t>(k)], "GrowingPolytope: row handle");
  const std::size_t q = static_cast<std::size_t>(k);
  glp_set_row_bnds(prob_, k + 1, GLP_UP, 0.0, (g_[q] + relax) / scale_);
  const double v = solve(f_[q], nullptr);
  glp_set_row_bnds(prob_, k + 1, GLP_UP, 0.0, g_[q] / scale_);
  return v;
}

void GrowingPolytope::drop(int k) {
  TUBEWALK_DEMAND(k >= 0 && k < handles(), "GrowingPolytope: row handle");
  const std::size_t q = static_cast<std::size_t>(k);
  if (!alive_[q]) return;
  glp_set_row_bnds(prob_, k + 1, GLP_FR, 0.0, 0.0);
  alive_[q] = false;
  --active_;
  dense_valid_ = false;
  basis_.clear();
}

std::vector<int> GrowingPolytope::activeRows() const {
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(active_));
  for (int k = 0; k < handles(); ++k)
    if (alive_[static_cast<std::size_t>(k)]) out.push_back(k);
  return out;
}

GrowingPolytope GrowingPolytope::compacted(std::vector<int>* new_handle) const {
  GrowingPolytope out(n_, scale_);
  if (new_handle != nullptr) new_handle->assign(f_.size(), -1);
  for (std::size_t q = 0; q < f_.size(); ++q)
    if (alive_[q]) {
      const int h = out.addRow(f_[q], g_[q]);
      if (new_handle != nullptr) (*new_handle)[q] = h;
    }
  out.solves_ = solves_;
  out.warm_solves_ = warm_solves_;
  return out;
}

core::HPolytope keptRows(Index n, const std::vector<VectorXd>& f, const std::vector<double>& g,
                         const std::vector<bool>& keep) {
  Index cnt = 0;
  for (std::size_t q = 0; q < f.size(); ++q) cnt += keep[q] ? 1 : 0;
  MatrixXd H(cnt, n);
  VectorXd h(cnt);
  Index at = 0;
  for (std::size_t q = 0; q < f.size(); ++q)
    if (keep[q]) {
      H.row(at) = f[q].transpose();
      h[at++] = g[q];
    }
  return core::HPolytope(std::move(H), std::move(h));
}

core::HPolytope GrowingPolytope::polytope() const {
  return keptRows(n_, f_, g_, alive_);
}

}  // namespace tubewalk::design
