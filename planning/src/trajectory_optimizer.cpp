// Direct multiple shooting with Ipopt 3.11 (TNLP interface). See trajectory_optimizer.hpp.
#include "tubewalk/planning/trajectory_optimizer.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include "ipopt_lock.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::planning {

std::mutex& ipoptMutex() {
  static std::mutex m;
  return m;
}

namespace {

constexpr double kIpoptInf = 2e19;

double finiteOr(double v, double inf) { return std::isfinite(v) ? v : inf; }

/// The grid node of a waypoint at fraction `at` of N intervals: the nearest interior node.
int waypointSample(double at, int N) {
  return std::clamp(static_cast<int>(std::lround(at * N)), 1, std::max(1, N - 1));
}

/// Classical RK4 over `substeps` equal sub-steps of length h / substeps, input held. The same
/// arithmetic as core::DiscreteModel (rk4), with h allowed to be a decision variable.
template <class S>
void rk4(const core::ContinuousModel& model, const VectorX<S>& x, const VectorX<S>& u, const S& h, int substeps,
         VectorX<S>& out) {
  const S hs = h / S(static_cast<double>(substeps));
  VectorX<S> xc = x;
  VectorX<S> k1(x.size()), k2(x.size()), k3(x.size()), k4(x.size()), tmp(x.size());
  for (int s = 0; s < substeps; ++s) {
    model.rhs(xc, u, k1);
    tmp = xc + (hs / S(2)) * k1;
    model.rhs(tmp, u, k2);
    tmp = xc + (hs / S(2)) * k2;
    model.rhs(tmp, u, k3);
    tmp = xc + hs * k3;
    model.rhs(tmp, u, k4);
    xc = xc + (hs / S(6)) * (k1 + S(2) * k2 + S(2) * k3 + k4);
  }
  out = xc;
}

/// One phase of the shooting problem: N intervals, either of fixed length (the model's RK4 map at
/// T_s through core::DiscreteModel) or of variable length T/N (free time, T the last variable).
class ShootingNlp final : public Ipopt::TNLP {
 public:
  ShootingNlp(const OcpProblem& p, int intervals, bool free_time, double fixed_step, int substeps,
              std::vector<double> guess, bool exact_hessian)
      : p_(p),
        exact_hessian_(exact_hessian),
        N_(intervals),
        free_(free_time),
        h_(fixed_step),
        substeps_(substeps),
        n_(p.model->stateDim()),
        m_(p.model->inputDim()),
        nobs_(static_cast<int>(p.obstacles.size())),
        guess_(std::move(guess)),
        discrete_(p.model, core::Discretization{core::DiscretizationMethod::kRk4, substeps, fixed_step}) {
    nd_ = n_ + m_ + (free_ ? 1 : 0);
    fval_.assign(static_cast<std::size_t>(N_), VectorXd::Zero(n_));
    fjac_.assign(static_cast<std::size_t>(N_), MatrixXd::Zero(n_, nd_));
    for (VectorXd* v : {&hx_, &ht_, &hk1_, &hk2_, &hk3_, &hk4_}) v->setZero(n_);
    hu_.setZero(m_);
  }

  [[nodiscard]] int numVars() const { return N_ * (n_ + m_) + n_ + (free_ ? 1 : 0); }
  [[nodiscard]] int ix(int k) const { return k * (n_ + m_); }
  [[nodiscard]] int iu(int k) const { return k * (n_ + m_) + n_; }
  [[nodiscard]] int iT() const { return N_ * (n_ + m_) + n_; }
  [[nodiscard]] int numObsRows() const { return N_ > 1 ? (N_ - 1) * nobs_ : 0; }

  const std::vector<double>& solution() const { return sol_; }
  double objective() const { return obj_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = numVars();
    m = N_ * n_ + numObsRows();
    nnz_jac_g = N_ * n_ * (n_ + m_ + 1 + (free_ ? 1 : 0)) + numObsRows() * 2;
    const int nb = n_ + m_;
    nnz_h_lag = exact_hessian_ ? N_ * (nb * (nb + 1) / 2 + (free_ ? nb : 0)) + (free_ ? 1 : 0) : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    (void)n;
    for (int k = 0; k <= N_; ++k) {
      for (int i = 0; i < n_; ++i) {
        double lo = finiteOr(p_.state_bounds.lower[i], -kIpoptInf);
        double up = finiteOr(p_.state_bounds.upper[i], kIpoptInf);
        if (k == 0) lo = up = p_.x_start[i];
        if (k == N_ && !goalFree(i)) lo = up = p_.x_goal[i];
        if (k > 0 && k < N_ && (i == p_.position_x || i == p_.position_z)) {
          for (const auto& w : p_.waypoints) {
            if (waypointSample(w.at, N_) != k) continue;
            const double c = i == p_.position_x ? w.x : w.z;
            lo = std::max(lo, c - w.tolerance);
            up = std::min(up, c + w.tolerance);
          }
        }
        x_l[ix(k) + i] = lo;
        x_u[ix(k) + i] = up;
      }
      if (k == N_) break;
      for (int j = 0; j < m_; ++j) {
        double lo = p_.input_bounds.lower[j], up = p_.input_bounds.upper[j];
        if (k == 0 && p_.u_start) lo = up = (*p_.u_start)[j];
        x_l[iu(k) + j] = lo;
        x_u[iu(k) + j] = up;
      }
    }
    if (free_) {
      x_l[iT()] = p_.min_duration;
      x_u[iT()] = p_.max_duration;
    }
    // Obstacle rows get a small positive lower bound: Ipopt relaxes inequalities by
    // bound_relax_factor (1e-8), and the clearance must hold with the stated margin exactly.
    constexpr double kObstacleSlack = 1e-6;
    for (int r = 0; r < m; ++r) {
      const bool dyn = r < N_ * n_;
      g_l[r] = dyn ? 0.0 : kObstacleSlack;
      g_u[r] = dyn ? 0.0 : kIpoptInf;
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    std::copy(guess_.begin(), guess_.begin() + n, x);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number& obj) override {
    const double h = step(z);
    double sum = 0.0;
    for (int k = 0; k < N_; ++k) sum += stage(z, k);
    obj = h * sum + (free_ ? p_.time_weight * z[iT()] : 0.0);
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* z, bool, Ipopt::Number* grad) override {
    std::fill(grad, grad + n, 0.0);
    const double h = step(z);
    double sum = 0.0;
    for (int k = 0; k < N_; ++k) {
      sum += stage(z, k);
      for (int i = 0; i < n_; ++i) grad[ix(k) + i] = 2.0 * h * p_.state_weight[i] * (z[ix(k) + i] - p_.x_goal[i]);
      for (int j = 0; j < m_; ++j) grad[iu(k) + j] = 2.0 * h * p_.input_weight[j] * (z[iu(k) + j] - p_.u_goal[j]);
    }
    if (free_) grad[iT()] = sum / N_ + p_.time_weight;
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* z, bool new_x, Ipopt::Index, Ipopt::Number* g) override {
    if (new_x) jac_valid_ = false;
    if (!jac_valid_) stepValues(z);
    for (int k = 0; k < N_; ++k)
      for (int i = 0; i < n_; ++i) g[k * n_ + i] = fval_[static_cast<std::size_t>(k)][i] - z[ix(k + 1) + i];
    int r = N_ * n_;
    for (int k = 1; k < N_; ++k) {
      const double px = z[ix(k) + p_.position_x], pz = z[ix(k) + p_.position_z];
      for (const auto& o : p_.obstacles) g[r++] = o.smoothConstraint(px, pz, p_.obstacle_margin);
    }
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* z, bool new_x, Ipopt::Index, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < N_; ++k) {
        for (int i = 0; i < n_; ++i) {
          const int row = k * n_ + i;
          for (int c = 0; c < n_ + m_; ++c) {
            iRow[e] = row;
            jCol[e++] = ix(k) + c;
          }
          iRow[e] = row;
          jCol[e++] = ix(k + 1) + i;
          if (free_) {
            iRow[e] = row;
            jCol[e++] = iT();
          }
        }
      }
      int r = N_ * n_;
      for (int k = 1; k < N_; ++k) {
        for (int o = 0; o < nobs_; ++o, ++r) {
          iRow[e] = r;
          jCol[e++] = ix(k) + p_.position_x;
          iRow[e] = r;
          jCol[e++] = ix(k) + p_.position_z;
        }
      }
      return true;
    }
    if (new_x) jac_valid_ = false;
    if (!jac_valid_) stepJacobians(z);
    for (int k = 0; k < N_; ++k) {
      const MatrixXd& J = fjac_[static_cast<std::size_t>(k)];
      for (int i = 0; i < n_; ++i) {
        for (int c = 0; c < n_ + m_; ++c) values[e++] = J(i, c);
        values[e++] = -1.0;
        if (free_) values[e++] = J(i, n_ + m_);  // ∂f/∂T
      }
    }
    using Ad2 = Eigen::AutoDiffScalar<Eigen::Vector2d>;
    for (int k = 1; k < N_; ++k) {
      const Ad2 px(z[ix(k) + p_.position_x], 2, 0), pz(z[ix(k) + p_.position_z], 2, 1);
      for (const auto& o : p_.obstacles) {
        const Ad2 c = o.smoothConstraint(px, pz, p_.obstacle_margin);
        values[e++] = c.derivatives()[0];
        values[e++] = c.derivatives()[1];
      }
    }
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number* z, bool new_x, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol,
              Ipopt::Number* values) override {
    if (!exact_hessian_) return false;
    const int nb = n_ + m_;
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < N_; ++k) {
        for (int r = 0; r < nb; ++r)
          for (int c = 0; c <= r; ++c) {
            iRow[e] = ix(k) + r;
            jCol[e++] = ix(k) + c;
          }
        if (free_)
          for (int c = 0; c < nb; ++c) {
            iRow[e] = iT();
            jCol[e++] = ix(k) + c;
          }
      }
      if (free_) {
        iRow[e] = iT();
        jCol[e++] = iT();
      }
      return true;
    }
    if (new_x) jac_valid_ = false;
    const double h = step(z);
    const int obs_row0 = N_ * n_;
    double tt = 0.0;
    MatrixXd H(nd_, nd_);
    for (int k = 0; k < N_; ++k) {
      const Eigen::Map<const VectorXd> lam(lambda + k * n_, n_);
      dynamicsHessian(z, k, lam, H);
      // Cost: (T/N) Σ stage (+ w_T T), stage quadratic in (x_k, u_k).
      for (int i = 0; i < n_; ++i) H(i, i) += obj_factor * 2.0 * h * p_.state_weight[i];
      for (int j = 0; j < m_; ++j) H(n_ + j, n_ + j) += obj_factor * 2.0 * h * p_.input_weight[j];
      if (free_) {
        for (int i = 0; i < n_; ++i)
          H(n_ + m_, i) += obj_factor * 2.0 * p_.state_weight[i] * (z[ix(k) + i] - p_.x_goal[i]) / N_;
        for (int j = 0; j < m_; ++j)
          H(n_ + m_, n_ + j) += obj_factor * 2.0 * p_.input_weight[j] * (z[iu(k) + j] - p_.u_goal[j]) / N_;
      }
      if (k >= 1) {
        const double px = z[ix(k) + p_.position_x], pz = z[ix(k) + p_.position_z];
        for (int o = 0; o < nobs_; ++o) {
          const double mult = lambda[obs_row0 + (k - 1) * nobs_ + o];
          const Eigen::Vector2d d = p_.obstacles[static_cast<std::size_t>(o)].smoothHessianDiagonal(px, pz, p_.obstacle_margin);
          H(p_.position_x, p_.position_x) += mult * d[0];
          H(p_.position_z, p_.position_z) += mult * d[1];
        }
      }
      for (int r = 0; r < nb; ++r)
        for (int c = 0; c <= r; ++c) values[e++] = H(r, c);
      if (free_) {
        for (int c = 0; c < nb; ++c) values[e++] = H(n_ + m_, c);
        tt += H(n_ + m_, n_ + m_);
      }
    }
    if (free_) values[e++] = tt;
    return true;
  }

  /// Progress (core/budget.hpp): Ipopt iteration, objective and constraint violation, at most
  /// every 0.5 s.
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number obj_value, Ipopt::Number inf_pr,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    const auto now = std::chrono::steady_clock::now();
    if (deadline_ && now > *deadline_) return false;  // wall deadline: Ipopt stops (User_Requested_Stop)
    if (core::activeBudget() != nullptr && (iter == 0 || now - last_report_ >= std::chrono::milliseconds(500))) {
      last_report_ = now;
      core::reportProgress("plan: Ipopt iteration " + std::to_string(iter) + ", objective " +
                           core::shortNumber(obj_value) + ", constraint violation " + core::shortNumber(inf_pr));
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* z, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number obj_value, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    sol_.assign(z, z + n);
    obj_ = obj_value;
  }

  /// Trajectory from a variable vector.
  [[nodiscard]] Trajectory unpack(const std::vector<double>& z) const {
    Trajectory tr;
    tr.step = step(z.data());
    for (int k = 0; k <= N_; ++k) {
      tr.x.emplace_back(Eigen::Map<const VectorXd>(z.data() + ix(k), n_));
      if (k < N_)
        tr.u.emplace_back(Eigen::Map<const VectorXd>(z.data() + iu(k), m_));
      else
        tr.u.push_back(p_.u_goal);
    }
    return tr;
  }

 private:
  [[nodiscard]] bool goalFree(int i) const {
    return !p_.goal_free.empty() && p_.goal_free[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] double step(const double* z) const { return free_ ? z[iT()] / N_ : h_; }
  [[nodiscard]] double stage(const double* z, int k) const {
    double s = 0.0;
    for (int i = 0; i < n_; ++i) {
      const double d = z[ix(k) + i] - p_.x_goal[i];
      s += p_.state_weight[i] * d * d;
    }
    for (int j = 0; j < m_; ++j) {
      const double d = z[iu(k) + j] - p_.u_goal[j];
      s += p_.input_weight[j] * d * d;
    }
    return s;
  }

  /// λᵀ f_k(w) in double, w = (x_k, u_k[, T]): the RK4 map of this phase (the arithmetic of rk4(),
  /// into preallocated buffers: no allocation per call).
  double lagrangianValue(const VectorXd& w, const Eigen::Ref<const VectorXd>& lam) {
    hx_ = w.head(n_);
    hu_ = w.segment(n_, m_);
    const double hs = (free_ ? w[n_ + m_] / double(N_) : h_) / static_cast<double>(substeps_);
    for (int s = 0; s < substeps_; ++s) {
      p_.model->rhs(hx_, hu_, hk1_);
      ht_ = hx_ + (hs / 2.0) * hk1_;
      p_.model->rhs(ht_, hu_, hk2_);
      ht_ = hx_ + (hs / 2.0) * hk2_;
      p_.model->rhs(ht_, hu_, hk3_);
      ht_ = hx_ + hs * hk3_;
      p_.model->rhs(ht_, hu_, hk4_);
      hx_ += (hs / 6.0) * (hk1_ + 2.0 * hk2_ + 2.0 * hk3_ + hk4_);
    }
    return lam.dot(hx_);
  }

  /// H = ∇²_w (λᵀ f_k): second forward differences of the scalar λᵀ f_k in double,
  ///   H_ij ≈ [φ(w + ε_i e_i + ε_j e_j) − φ(w + ε_i e_i) − φ(w + ε_j e_j) + φ(w)] / (ε_i ε_j),
  /// ε_j = 1e-4 (1 + |w_j|) (≈ ε_mach^¼: truncation O(ε), rounding O(ε_mach |λᵀf| / ε²)).
  /// (n+m)(n+m+3)/2 + 1 double RK4 maps per interval instead of n+m AutoDiff ones: the AutoDiff
  /// maps allocate per scalar operation and were ≈ 60 % of a replan's CPU (decision 110).
  void dynamicsHessian(const double* z, int k, const Eigen::Ref<const VectorXd>& lam, MatrixXd& H) {
    VectorXd w(nd_);
    for (int i = 0; i < n_ + m_; ++i) w[i] = z[ix(k) + i];
    if (free_) w[n_ + m_] = z[iT()];
    const double f0 = lagrangianValue(w, lam);
    VectorXd eps(nd_), fi(nd_);
    VectorXd wp = w;
    for (int j = 0; j < nd_; ++j) {
      eps[j] = 1e-4 * (1.0 + std::abs(w[j]));
      wp[j] = w[j] + eps[j];
      fi[j] = lagrangianValue(wp, lam);
      wp[j] = w[j];
    }
    for (int i = 0; i < nd_; ++i) {
      wp[i] = w[i] + eps[i];
      for (int j = i; j < nd_; ++j) {
        wp[j] += eps[j];
        const double fij = lagrangianValue(wp, lam);
        wp[j] = j == i ? w[i] + eps[i] : w[j];
        H(i, j) = H(j, i) = (fij - fi[i] - fi[j] + f0) / (eps[i] * eps[j]);
      }
      wp[i] = w[i];
    }
  }

  void stepValues(const double* z) {
    VectorXd out(n_);
    for (int k = 0; k < N_; ++k) {
      const Eigen::Map<const VectorXd> x(z + ix(k), n_), u(z + iu(k), m_);
      if (free_) {
        rk4<double>(*p_.model, x, u, step(z), substeps_, out);
      } else {
        discrete_.step<double>(x, u, out);
      }
      fval_[static_cast<std::size_t>(k)] = out;
    }
  }

  void stepJacobians(const double* z) {
    VectorX<AutoDiff> xa(n_), ua(m_), fa(n_);
    for (int k = 0; k < N_; ++k) {
      for (int i = 0; i < n_; ++i) xa[i] = AutoDiff(z[ix(k) + i], nd_, i);
      for (int j = 0; j < m_; ++j) ua[j] = AutoDiff(z[iu(k) + j], nd_, n_ + j);
      if (free_) {
        const AutoDiff T(z[iT()], nd_, n_ + m_);
        rk4<AutoDiff>(*p_.model, xa, ua, AutoDiff(T / double(N_)), substeps_, fa);
      } else {
        discrete_.step<AutoDiff>(xa, ua, fa);
      }
      auto& val = fval_[static_cast<std::size_t>(k)];
      auto& J = fjac_[static_cast<std::size_t>(k)];
      for (int i = 0; i < n_; ++i) {
        val[i] = fa[i].value();
        if (fa[i].derivatives().size() == nd_)
          J.row(i) = fa[i].derivatives().transpose();
        else
          J.row(i).setZero();
      }
    }
    jac_valid_ = true;
  }

  const OcpProblem& p_;
  bool exact_hessian_;
  int N_;
  bool free_;
  double h_;
  int substeps_;
  int n_, m_, nobs_, nd_ = 0;
  std::chrono::steady_clock::time_point last_report_{};  // progress throttle

 public:
  std::optional<std::chrono::steady_clock::time_point> deadline_;  ///< wall deadline (OcpOptions)

 private:
  std::vector<double> guess_;
  core::DiscreteModel discrete_;
  std::vector<VectorXd> fval_;
  std::vector<MatrixXd> fjac_;
  VectorXd hx_, hu_, ht_, hk1_, hk2_, hk3_, hk4_;  // lagrangianValue's buffers
  bool jac_valid_ = false;
  std::vector<double> sol_;
  double obj_ = 0.0;
};

OcpStatus mapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return OcpStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level:
      return OcpStatus::kAcceptable;
    case Ipopt::Maximum_Iterations_Exceeded:
      return OcpStatus::kMaxIterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop:  // the wall deadline (intermediate_callback)
      return OcpStatus::kTimeout;
    case Ipopt::Infeasible_Problem_Detected:
      return OcpStatus::kInfeasible;
    default:
      return OcpStatus::kFailed;
  }
}

struct PhaseResult {
  OcpStatus status = OcpStatus::kFailed;
  std::string ipopt_status;
  Trajectory trajectory;
  double objective = 0.0;
  int iterations = 0;
};

PhaseResult solvePhase(const OcpProblem& p, const OcpOptions& o, int intervals, bool free_time, double fixed_step,
                       int substeps, const Trajectory& guess, double guess_duration, bool warm_phase,
                       std::ostringstream& log) {
  const int n = p.model->stateDim(), m = p.model->inputDim();
  std::vector<double> z;
  z.reserve(static_cast<std::size_t>(intervals * (n + m) + n + 1));
  for (int k = 0; k <= intervals; ++k) {
    const double s = static_cast<double>(k) / intervals;
    const VectorXd x = guess.stateAt(s);
    z.insert(z.end(), x.data(), x.data() + n);
    if (k < intervals) {
      VectorXd u = guess.inputAt(s);
      u = u.cwiseMax(p.input_bounds.lower).cwiseMin(p.input_bounds.upper);
      z.insert(z.end(), u.data(), u.data() + m);
    }
  }
  if (free_time) z.push_back(std::clamp(guess_duration, p.min_duration, p.max_duration));

  Ipopt::SmartPtr<ShootingNlp> nlp = new ShootingNlp(p, intervals, free_time, fixed_step, substeps, std::move(z), o.exact_hessian);
  nlp->deadline_ = o.wall_deadline;
  PhaseResult out;
  std::lock_guard<std::mutex> lock(ipoptMutex());
  if (o.wall_deadline && std::chrono::steady_clock::now() > *o.wall_deadline) {
    out.status = OcpStatus::kTimeout;
    out.ipopt_status = "wall deadline passed before the solve (waiting for the Ipopt mutex)";
    return out;
  }
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false, false);
  if (o.print_level > 0) {
    Ipopt::SmartPtr<Ipopt::StreamJournal> j = new Ipopt::StreamJournal("tubewalk_capture",
                                                                       static_cast<Ipopt::EJournalLevel>(o.print_level));
    j->SetOutputStream(&log);
    app->Jnlst()->AddJournal(Ipopt::GetRawPtr(j));
  }
  auto& opt = *app->Options();
  opt.SetStringValue("sb", "yes");
  opt.SetIntegerValue("print_level", 0);
  opt.SetStringValue("hessian_approximation", o.exact_hessian ? "exact" : "limited-memory");
  opt.SetIntegerValue("max_iter", o.max_iterations);
  opt.SetNumericValue("tol", o.tolerance);
  opt.SetNumericValue("constr_viol_tol", o.constraint_tolerance);
  opt.SetNumericValue("acceptable_constr_viol_tol", 1e-8);
  opt.SetNumericValue("max_cpu_time", o.max_seconds);
  opt.SetStringValue("linear_solver", o.linear_solver);
  opt.SetStringValue("mu_strategy", "adaptive");
  opt.SetIntegerValue("limited_memory_max_history", 20);
  (void)warm_phase;
  opt.SetNumericValue("mu_init", o.mu_init);
  opt.SetNumericValue("bound_push", o.bound_push);
  opt.SetNumericValue("bound_frac", std::min(0.5, o.bound_push));
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    out.ipopt_status = "Ipopt initialisation failed";
    return out;
  }
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  out.status = mapStatus(st);
  out.ipopt_status = "Ipopt return status " + std::to_string(static_cast<int>(st));
  if (Ipopt::IsValid(app->Statistics())) out.iterations = app->Statistics()->IterationCount();
  if (!nlp->solution().empty()) {
    out.trajectory = nlp->unpack(nlp->solution());
    out.objective = nlp->objective();
  } else {
    out.status = OcpStatus::kFailed;
  }
  return out;
}

Trajectory straightLine(const OcpProblem& p, double duration, double step) {
  Trajectory tr;
  const int N = std::max(1, static_cast<int>(std::lround(duration / step)));
  tr.step = duration / N;
  // Knots in normalised time: the start, each waypoint's position, the goal.
  std::vector<double> ts{0.0};
  std::vector<Eigen::Vector2d> ps{{p.x_start[p.position_x], p.x_start[p.position_z]}};
  for (const auto& w : p.waypoints) {
    ts.push_back(w.at);
    ps.emplace_back(w.x, w.z);
  }
  ts.push_back(1.0);
  ps.emplace_back(p.x_goal[p.position_x], p.x_goal[p.position_z]);
  for (int k = 0; k <= N; ++k) {
    const double s = static_cast<double>(k) / N;
    VectorXd x = (1.0 - s) * p.x_start + s * p.x_goal;
    for (int i = 0; i < x.size(); ++i)
      if (!p.goal_free.empty() && p.goal_free[static_cast<std::size_t>(i)]) x[i] = p.x_start[i];
    if (!p.waypoints.empty()) {
      std::size_t j = 0;
      while (j + 2 < ts.size() && s > ts[j + 1]) ++j;
      const double a = ts[j + 1] > ts[j] ? std::clamp((s - ts[j]) / (ts[j + 1] - ts[j]), 0.0, 1.0) : 1.0;
      const Eigen::Vector2d q = (1.0 - a) * ps[j] + a * ps[j + 1];
      x[p.position_x] = q.x();
      x[p.position_z] = q.y();
    }
    tr.x.push_back(x);
    tr.u.push_back(p.u_goal);
  }
  return tr;
}

/// A solution on intervals of b samples as a trajectory at T_s: node k of the solution is sample
/// k·b, the samples between by the T_s map from the node with the node's input (held).
Trajectory expandBlocks(const OcpProblem& p, const Trajectory& coarse, int b) {
  const core::DiscreteModel f(p.model, core::Discretization{core::DiscretizationMethod::kRk4, p.substeps, p.sample_time});
  Trajectory tr;
  tr.step = p.sample_time;
  const int Nc = coarse.intervals();
  VectorXd x, next;
  for (int k = 0; k < Nc; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    x = coarse.x[ku];
    for (int j = 0; j < b; ++j) {
      tr.x.push_back(x);
      tr.u.push_back(coarse.u[ku]);
      if (j + 1 < b) {
        f.step<double>(x, coarse.u[ku], next);
        x = next;
      }
    }
  }
  tr.x.push_back(coarse.x.back());
  tr.u.push_back(coarse.u.back());
  return tr;
}

/// Every sample inside the state bounds (1e-7) and every obstacle margin (1e-7): checkReference's
/// tolerances.
bool insideBounds(const OcpProblem& p, const Trajectory& tr) {
  for (const auto& x : tr.x) {
    for (Index i = 0; i < x.size(); ++i)
      if (x[i] < p.state_bounds.lower[i] - 1e-7 || x[i] > p.state_bounds.upper[i] + 1e-7) return false;
    for (const auto& ob : p.obstacles)
      if (ob.distance(x[p.position_x], x[p.position_z]) - p.obstacle_margin < -1e-7) return false;
  }
  return true;
}

}  // namespace

std::string toString(OcpStatus s) {
  switch (s) {
    case OcpStatus::kSolved:
      return "solved";
    case OcpStatus::kAcceptable:
      return "acceptable";
    case OcpStatus::kMaxIterations:
      return "max_iterations";
    case OcpStatus::kTimeout:
      return "timeout";
    case OcpStatus::kInfeasible:
      return "infeasible";
    case OcpStatus::kFailed:
      return "failed";
  }
  return "failed";
}

bool isUsable(OcpStatus s) { return s == OcpStatus::kSolved || s == OcpStatus::kAcceptable; }

void OcpProblem::validate() const {
  if (!model) throw InputError("model", "null", "a model is required");
  const int n = model->stateDim(), m = model->inputDim();
  auto need = [](bool ok, const std::string& field, const std::string& value, const std::string& rule) {
    if (!ok) throw InputError(field, value, rule);
  };
  need(sample_time > 0.0 && std::isfinite(sample_time), "sample_time", std::to_string(sample_time), "must be > 0");
  need(substeps >= 1, "substeps", std::to_string(substeps), "must be >= 1");
  need(x_start.size() == n && x_start.allFinite(), "start", std::to_string(x_start.size()),
       "must have " + std::to_string(n) + " finite entries");
  need(x_goal.size() == n && x_goal.allFinite(), "goal", std::to_string(x_goal.size()),
       "must have " + std::to_string(n) + " finite entries");
  need(goal_free.empty() || static_cast<int>(goal_free.size()) == n, "goal.free", std::to_string(goal_free.size()),
       "must be empty or have one flag per state");
  need(u_goal.size() == m && u_goal.allFinite(), "goal input", std::to_string(u_goal.size()),
       "must have " + std::to_string(m) + " finite entries");
  need(!u_start || u_start->size() == m, "start input", "", "must have " + std::to_string(m) + " entries");
  need(state_bounds.dim() == n && !state_bounds.empty(), "state_bounds", std::to_string(state_bounds.dim()),
       "must be a non-empty box of dimension " + std::to_string(n));
  need(input_bounds.dim() == m && !input_bounds.empty() && input_bounds.lower.allFinite() &&
           input_bounds.upper.allFinite(),
       "input_bounds", std::to_string(input_bounds.dim()), "must be a finite non-empty box of dimension " + std::to_string(m));
  need(position_x >= 0 && position_x < n && position_z >= 0 && position_z < n && position_x != position_z,
       "position", std::to_string(position_x) + "," + std::to_string(position_z), "must be two distinct state indices");
  need(state_weight.size() == n && (state_weight.array() >= 0).all(), "weights.state", "",
       "must have " + std::to_string(n) + " entries >= 0");
  need(input_weight.size() == m && (input_weight.array() >= 0).all(), "weights.input", "",
       "must have " + std::to_string(m) + " entries >= 0");
  need(time_weight >= 0.0, "weights.time", std::to_string(time_weight), "must be >= 0");
  need(min_duration >= sample_time && max_duration >= min_duration && std::isfinite(max_duration), "duration",
       std::to_string(min_duration) + ".." + std::to_string(max_duration), "must satisfy T_s <= min <= max < inf");
  need(obstacle_margin >= 0.0, "obstacle_margin", std::to_string(obstacle_margin), "must be >= 0");
  double previous = 0.0;
  for (const auto& w : waypoints) {
    need(w.at > previous && w.at < 1.0, "waypoints.at", std::to_string(w.at), "must increase within (0, 1)");
    need(std::isfinite(w.x) && std::isfinite(w.z) && w.tolerance >= 0.0 && std::isfinite(w.tolerance), "waypoints",
         std::to_string(w.x) + "," + std::to_string(w.z), "must be finite with tolerance >= 0");
    previous = w.at;
  }
  for (const auto& o : obstacles) {
    const bool ok = o.shape == Obstacle::Shape::kCircle ? o.radius > 0.0 : (o.hx > 0.0 && o.hz > 0.0);
    need(ok, "obstacles." + o.name, "", "sizes must be > 0");
  }
}

double dynamicsResidual(const core::ContinuousModel& model, const Trajectory& tr, int substeps) {
  const core::DiscreteModel f(std::shared_ptr<const core::ContinuousModel>(model.clone()),
                              core::Discretization{core::DiscretizationMethod::kRk4, substeps, tr.step});
  double worst = 0.0;
  for (int k = 0; k < tr.intervals(); ++k) {
    const VectorXd next = f.step(tr.x[static_cast<std::size_t>(k)], tr.u[static_cast<std::size_t>(k)]);
    worst = std::max(worst, (next - tr.x[static_cast<std::size_t>(k) + 1]).lpNorm<Eigen::Infinity>());
  }
  return worst;
}

OcpResult optimizeTrajectory(const OcpProblem& p, const OcpOptions& o, const Trajectory* warm_start) {
  p.validate();
  const auto t0 = std::chrono::steady_clock::now();
  OcpResult res;
  std::ostringstream log;
  Trajectory guess;
  double duration = 0.5 * (p.min_duration + p.max_duration);
  if (warm_start != nullptr && warm_start->intervals() >= 1) {
    guess = *warm_start;
    duration = std::clamp(warm_start->duration(), p.min_duration, p.max_duration);
  } else {
    guess = straightLine(p, duration, p.sample_time);
  }

  if (p.freeTime()) {
    log << "== phase 1: free final time, " << o.coarse_intervals << " coarse intervals\n";
    PhaseResult ph1 = solvePhase(p, o, o.coarse_intervals, true, p.sample_time, o.coarse_substeps, guess, duration, false, log);
    res.iterations += ph1.iterations;
    if (!isUsable(ph1.status)) {
      res.status = ph1.status;
      res.message = "phase 1 (free final time): " + toString(ph1.status) + " (" + ph1.ipopt_status + ")";
      res.trajectory = ph1.trajectory;
      res.log = log.str();
      res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return res;
    }
    guess = ph1.trajectory;
    duration = ph1.trajectory.duration();
  }
  res.coarse_duration = duration;
  int N = static_cast<int>(std::ceil(duration / p.sample_time - 1e-6));
  if (N * p.sample_time > p.max_duration + 1e-9) N = static_cast<int>(std::floor(p.max_duration / p.sample_time + 1e-9));
  N = std::max(N, 1);
  int b = std::max(1, o.block);
  if (b > 1 && N % b != 0) {
    const int up = (N / b + 1) * b, down = (N / b) * b;
    if (up * p.sample_time <= p.max_duration + 1e-9)
      N = up;
    else if (down >= b && down * p.sample_time >= p.min_duration - 1e-9)
      N = down;
    else
      b = 1;
  }
  if (b > 1 && N / b < 2) b = 1;
  PhaseResult ph2;
  bool fine = true;  // the T_s grid is still to be solved
  if (b > 1) {
    // Intervals of b samples on tightened state bounds, expanded to T_s.
    OcpProblem pb = p;
    for (Index i = 0; i < pb.state_bounds.dim(); ++i) {
      const double lo = p.state_bounds.lower[i], up = p.state_bounds.upper[i];
      if (!std::isfinite(lo) || !std::isfinite(up)) continue;
      const double d = o.block_state_margin * (up - lo);
      pb.state_bounds.lower[i] = lo + d;
      pb.state_bounds.upper[i] = up - d;
    }
    log << "== phase 2: fixed grid, " << N / b << " intervals of " << b << " x " << p.sample_time << " s\n";
    ph2 = solvePhase(pb, o, N / b, false, b * p.sample_time, b * p.substeps, guess, duration, p.freeTime(), log);
    res.iterations += ph2.iterations;
    if (!ph2.trajectory.x.empty()) ph2.trajectory = expandBlocks(p, ph2.trajectory, b);
    const bool inside = !ph2.trajectory.x.empty() && insideBounds(p, ph2.trajectory);
    if (isUsable(ph2.status) && inside) {
      fine = false;
      res.message = "phase 2 (" + std::to_string(N / b) + " intervals of " + std::to_string(b) + " T_s, " +
                    std::to_string(N) + " samples): ";
    } else {
      log << "== phase 2 on blocks: " << toString(ph2.status)
          << (inside || ph2.trajectory.x.empty() ? "" : ", an intermediate sample leaves the bounds")
          << "; the T_s grid from its expansion\n";
      if (!ph2.trajectory.x.empty()) guess = ph2.trajectory;
    }
  }
  if (fine) {
    log << "== phase 2: fixed grid, " << N << " intervals of " << p.sample_time << " s\n";
    ph2 = solvePhase(p, o, N, false, p.sample_time, p.substeps, guess, duration, p.freeTime(), log);
    res.iterations += ph2.iterations;
    res.message = "phase 2 (T_s grid, " + std::to_string(N) + " intervals): ";
  }
  res.status = ph2.status;
  res.trajectory = ph2.trajectory;
  res.cost = ph2.objective;
  res.message += toString(ph2.status) + " (" + ph2.ipopt_status + ")";
  if (!res.trajectory.x.empty()) {
    res.max_dynamics_residual = dynamicsResidual(*p.model, res.trajectory, p.substeps);
    for (const auto& x : res.trajectory.x)
      for (const auto& ob : p.obstacles)
        res.max_obstacle_violation = std::max(
            res.max_obstacle_violation, p.obstacle_margin - ob.distance(x[p.position_x], x[p.position_z]));
    if (isUsable(res.status) && res.max_dynamics_residual > 1e-6) {
      res.status = OcpStatus::kFailed;
      res.message += "; dynamics residual " + std::to_string(res.max_dynamics_residual) + " > 1e-6";
    }
  }
  res.log = log.str();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tubewalk::planning
