#include "tubewalk/design/jacobian_polytope.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/interval.hpp"

namespace tubewalk::design {
namespace {

constexpr double kDegenerateWidth = 1e-12;

void checkBoxes(const core::DiscreteModel& model, const core::Box& states, const core::Box& inputs) {
  if (states.dim() != model.stateDim())
    throw InputError("region", std::to_string(states.dim()) + " states", "must have one range per state");
  if (inputs.dim() != model.inputDim())
    throw InputError("input_region", std::to_string(inputs.dim()) + " inputs", "must have one range per input");
  for (Index i = 0; i < states.dim(); ++i)
    if (!(states.lower[i] <= states.upper[i]) || !std::isfinite(states.lower[i]) || !std::isfinite(states.upper[i]))
      throw InputError("region." + model.continuous().stateNames()[static_cast<std::size_t>(i)],
                       "[" + std::to_string(states.lower[i]) + ", " + std::to_string(states.upper[i]) + "]",
                       "the Jacobian region must be a finite, non-empty range");
  for (Index i = 0; i < inputs.dim(); ++i)
    if (!(inputs.lower[i] <= inputs.upper[i]) || !std::isfinite(inputs.lower[i]) || !std::isfinite(inputs.upper[i]))
      throw InputError("input_region." + model.continuous().inputNames()[static_cast<std::size_t>(i)],
                       "[" + std::to_string(inputs.lower[i]) + ", " + std::to_string(inputs.upper[i]) + "]",
                       "the Jacobian region must be a finite, non-empty range");
}

double groupViolation(const core::ParameterGroup& g, const VectorXd& theta) {
  if (g.indices.size() == 1) {
    double lo = g.vertices.front()[0], hi = lo;
    for (const auto& v : g.vertices) {
      lo = std::min(lo, v[0]);
      hi = std::max(hi, v[0]);
    }
    const double t = theta[g.indices[0]];
    return std::max(lo - t, t - hi);
  }
  std::vector<Eigen::Vector2d> poly;
  for (const auto& v : g.vertices) poly.emplace_back(v[0], v[1]);
  return core::geometry::polygonViolation(poly, {theta[g.indices[0]], theta[g.indices[1]]});
}

}  // namespace

std::vector<VectorXd> parameterVertices(const std::vector<core::ParameterGroup>& groups, int p) {
  std::size_t total = 1;
  for (const auto& g : groups) total *= g.vertices.size();
  std::vector<VectorXd> out;
  out.reserve(total);
  VectorXd theta = VectorXd::Zero(p);
  for (std::size_t v = 0; v < total; ++v) {
    std::size_t r = v;
    for (const auto& g : groups) {
      const std::size_t k = r % g.vertices.size();
      r /= g.vertices.size();
      for (std::size_t c = 0; c < g.indices.size(); ++c) theta[g.indices[c]] = g.vertices[k][static_cast<Index>(c)];
    }
    out.push_back(theta);
  }
  return out;
}

bool parametricApplies(const core::DiscreteModel& model) {
  return model.discretization().method == core::DiscretizationMethod::kEuler && model.discretization().substeps == 1 &&
         model.continuous().affineJacobian().has_value();
}

JacobianEnclosure parametricEnclosure(const core::DiscreteModel& model, const core::Box& states,
                                      const core::Box& inputs, const core::ParameterEnclosureOptions& o) {
  checkBoxes(model, states, inputs);
  if (!(o.max_piece > 0.0 && o.max_piece <= 0.5 * 3.14159265358979323846 + 1e-12))
    throw InputError("design.polygon_piece_deg", std::to_string(o.max_piece * 180.0 / 3.14159265358979323846),
                     "must be in (0, 90]");
  if (o.disk_sides < 4) throw InputError("design.disk_sides", std::to_string(o.disk_sides), "must be >= 4");
  if (!(o.min_area_gain >= 0.0 && o.min_area_gain <= 1.0))
    throw InputError("design.min_area_gain", std::to_string(o.min_area_gain), "must be in [0, 1]");
  const auto par = model.continuous().affineJacobian();
  if (!par) throw InputError("design.enclosure", "parametric", "model " + model.continuous().name() + " has no affine Jacobian parametrisation");
  if (!parametricApplies(model))
    throw InputError("design.enclosure", "parametric",
                     "needs discretization euler with 1 substep (the discrete Jacobians are affine in the parameters only then); use interval");
  const int n = model.stateDim(), m = model.inputDim();
  const double ts = model.sampleTime();
  JacobianEnclosure e;
  e.method = "parametric";
  e.groups = par->enclose(states, inputs, o);
  std::set<int> seen;
  for (const auto& g : e.groups) {
    TUBEWALK_DEMAND(!g.vertices.empty(), "parameter group without vertices");
    TUBEWALK_DEMAND(g.indices.size() == 1 || g.indices.size() == 2, "parameter groups have one or two parameters");
    for (int i : g.indices) TUBEWALK_DEMAND(seen.insert(i).second, "parameter in two groups");
  }
  TUBEWALK_DEMAND(static_cast<int>(seen.size()) == par->count(), "every parameter must be in a group");
  const MatrixXd I = MatrixXd::Identity(n, n);
  for (const VectorXd& theta : parameterVertices(e.groups, par->count())) {
    MatrixXd Ac, Bc;
    par->jacobians(theta, Ac, Bc);
    e.ldi.vertices.push_back({I + ts * Ac, ts * Bc});
  }
  (void)m;
  return e;
}

JacobianEnclosure intervalEnclosure(const core::DiscreteModel& model, const core::Box& states, const core::Box& inputs,
                                    bool with_vertices, int max_varying_entries) {
  checkBoxes(model, states, inputs);
  using core::Interval;
  using core::IntervalDual;
  const int n = model.stateDim(), m = model.inputDim();
  VectorX<IntervalDual> x(n), u(m), xn(n);
  for (int i = 0; i < n; ++i) x[i] = IntervalDual(Interval(states.lower[i], states.upper[i]), n + m, i);
  for (int i = 0; i < m; ++i) u[i] = IntervalDual(Interval(inputs.lower[i], inputs.upper[i]), n + m, n + i);
  model.step(x, u, xn);
  JacobianEnclosure e;
  e.method = "interval";
  e.A_lower = e.A_upper = MatrixXd::Zero(n, n);
  e.B_lower = e.B_upper = MatrixXd::Zero(n, m);
  struct Var {
    bool isA;
    int r, c;
  };
  std::vector<Var> varying;
  for (int r = 0; r < n; ++r) {
    const auto& d = xn[r].d;
    for (int c = 0; c < n + m; ++c) {
      const Interval iv = d.empty() ? Interval(0.0) : d[static_cast<std::size_t>(c)];
      if (!std::isfinite(iv.lo) || !std::isfinite(iv.hi))
        throw InputError("design.enclosure", "interval", "the interval Jacobian is unbounded over the region (division by a range containing 0?)");
      if (c < n) {
        e.A_lower(r, c) = iv.lo;
        e.A_upper(r, c) = iv.hi;
      } else {
        e.B_lower(r, c - n) = iv.lo;
        e.B_upper(r, c - n) = iv.hi;
      }
      // Entries known only to rounding accuracy (e.g. T_s/m) are one value, not a range: they
      // would double the vertices for nothing (decision 14).
      if (iv.hi - iv.lo > kDegenerateWidth * (1.0 + std::abs(iv.mid()))) varying.push_back({c < n, r, c < n ? c : c - n});
    }
  }
  e.varying_entries = static_cast<int>(varying.size());
  if (!with_vertices) return e;
  if (e.varying_entries > max_varying_entries)
    throw InputError("design.enclosure", "interval",
                     std::to_string(e.varying_entries) + " varying Jacobian entries need 2^" +
                         std::to_string(e.varying_entries) + " vertices (limit 2^" + std::to_string(max_varying_entries) +
                         "); use a parametric enclosure or smaller regions");
  const unsigned long long total = 1ULL << varying.size();
  for (unsigned long long v = 0; v < total; ++v) {
    JacobianVertex jv{e.A_lower, e.B_lower};
    for (std::size_t t = 0; t < varying.size(); ++t)
      if ((v >> t) & 1ULL) {
        const auto& w = varying[t];
        if (w.isA) {
          jv.A(w.r, w.c) = e.A_upper(w.r, w.c);
        } else {
          jv.B(w.r, w.c) = e.B_upper(w.r, w.c);
        }
      }
    e.ldi.vertices.push_back(std::move(jv));
  }
  return e;
}

JacobianEnclosure encloseJacobians(const core::DiscreteModel& model, const core::Box& states, const core::Box& inputs,
                                   const VectorXd& x_center, const VectorXd& u_center,
                                   const JacobianEnclosureOptions& o) {
  JacobianEnclosure e;
  const bool param = o.method == JacobianEnclosureMethod::kParametric ||
                     (o.method == JacobianEnclosureMethod::kAuto && parametricApplies(model));
  if (param) {
    e = parametricEnclosure(model, states, inputs, o.parameters);
  } else {
    e = intervalEnclosure(model, states, inputs, true, o.max_varying_entries);
  }
  model.jacobians(x_center, u_center, e.ldi.A_nominal, e.ldi.B_nominal);
  if (static_cast<int>(e.ldi.vertices.size()) > o.vertex_warning)
    e.warnings.push_back(std::to_string(e.ldi.vertices.size()) + " Jacobian vertices (" + e.method +
                         " enclosure) exceed design.vertex_warning = " + std::to_string(o.vertex_warning) +
                         ": the SDP grows linearly with them");
  return e;
}

SampleCheckResult checkSampledJacobians(const core::DiscreteModel& model, const JacobianEnclosure& e,
                                        const core::Box& states, const core::Box& inputs, int samples,
                                        std::uint64_t seed) {
  SampleCheckResult r;
  r.worst_violation = -std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(seed);
  const int n = model.stateDim(), m = model.inputDim();
  const auto par = e.method.rfind("parametric", 0) == 0 ? model.continuous().affineJacobian() : std::nullopt;
  const double ts = model.sampleTime();
  const MatrixXd I = MatrixXd::Identity(n, n);
  VectorXd x(n), u(m);
  MatrixXd A, B, Ac, Bc;
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) x[i] = std::uniform_real_distribution<double>(states.lower[i], states.upper[i])(rng);
    for (int i = 0; i < m; ++i) u[i] = std::uniform_real_distribution<double>(inputs.lower[i], inputs.upper[i])(rng);
    model.jacobians(x, u, A, B);
    double viol = -std::numeric_limits<double>::infinity();
    if (par) {
      const VectorXd theta = par->evaluate(x, u);
      par->jacobians(theta, Ac, Bc);
      const double scale = 1.0 + std::max(A.cwiseAbs().maxCoeff(), B.cwiseAbs().maxCoeff());
      const double res = std::max((A - I - ts * Ac).cwiseAbs().maxCoeff(), (B - ts * Bc).cwiseAbs().maxCoeff()) / scale;
      r.worst_residual = std::max(r.worst_residual, res);
      for (const auto& g : e.groups) viol = std::max(viol, groupViolation(g, theta));
      if (res > 1e-9) viol = std::max(viol, res);
    } else {
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n + m; ++j) {
          const double v = j < n ? A(i, j) : B(i, j - n);
          const double lo = j < n ? e.A_lower(i, j) : e.B_lower(i, j - n);
          const double hi = j < n ? e.A_upper(i, j) : e.B_upper(i, j - n);
          const double tol = 1e-12 * (1.0 + std::abs(v));
          viol = std::max(viol, std::max(lo - v, v - hi) - tol);
        }
    }
    r.worst_violation = std::max(r.worst_violation, viol);
    if (viol > 1e-12) ++r.outside;
    ++r.samples;
  }
  if (r.samples == 0) r.worst_violation = 0.0;
  return r;
}

}  // namespace tubewalk::design
