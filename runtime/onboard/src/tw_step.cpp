// Freestanding tube-MPC step (tw.h): tubewalk::runtime::TubeMpc::step in float with every size
// fixed by the exported design (tw_design.h, docs/export-format.md). Builds for the Cortex-M4F
// (firmware/, -fno-exceptions -fno-rtti -DEIGEN_NO_MALLOC) and for the host (tests/firmware).
// Everything lives in static storage sized at compile time; nothing here touches the heap.
#include "tubewalk/onboard/tw.h"

#include <Eigen/Core>

#include "tubewalk/runtime/qp_solver.hpp"

namespace {

using tubewalk::runtime::isUsable;
using tubewalk::runtime::QpDims;
using tubewalk::runtime::QpSettings;
using tubewalk::runtime::SolveStatus;
using tubewalk::runtime::StartKind;
using tubewalk::runtime::TerminalKind;
using tubewalk::runtime::WarmStart;

constexpr int kNx = TW_NX;
constexpr int kNu = TW_NU;
constexpr int kNh = TW_NH;
constexpr int kNc0 = TW_NZ_CAP;
constexpr int kNcf = TW_XF_ROWS_CAP;

// External rows (docs/decisions.md 107): the QP reads Z_x and X_f from the exported const tables
// (flash on the chip) in place; neither the problem nor the solver holds a copy.
using Qp = tubewalk::runtime::StageQp<float, kNx, kNu, kNh, kNc0, kNcf, true>;
using Solver = tubewalk::runtime::QpSolver<float, kNx, kNu, kNh, kNc0, kNcf, true>;
using VecX = Eigen::Matrix<float, kNx, 1>;
using VecU = Eigen::Matrix<float, kNu, 1>;
using MapXX = Eigen::Map<const Eigen::Matrix<float, kNx, kNx, Eigen::RowMajor>>;
using MapUX = Eigen::Map<const Eigen::Matrix<float, kNu, kNx, Eigen::RowMajor>>;
using MapUU = Eigen::Map<const Eigen::Matrix<float, kNu, kNu, Eigen::RowMajor>>;
using MapX = Eigen::Map<const VecX>;
using MapU = Eigen::Map<const VecU>;

struct State {
  Qp qp;
  Solver solver;
  tw_info info;
  VecX dx, e;
  VecU ke;
  bool initialised = false;
  bool have_previous = false;
  uint32_t previous_k = 0;
};
State g_state;  // static storage, .bss (no constructor runs anything but zero/uninitialised Eigen storage)

#if TW_HAVE_REFERENCE
uint32_t sampleOf(uint32_t k) { return k < static_cast<uint32_t>(TW_SAMPLES) ? k : static_cast<uint32_t>(TW_SAMPLES - 1); }
int nodeOf(uint32_t k) { return tw_ref_node[sampleOf(k)]; }
MapX xRef(uint32_t k) { return MapX(tw_ref_x[sampleOf(k)]); }
MapU uRef(uint32_t k) { return MapU(tw_ref_u[sampleOf(k)]); }

/// A_k, B_k of the design map at the reference sample: the constant part plus the entries that
/// vary along the reference (docs/export-format.md, "LTV model").
template <class MA, class MB>
void jacobians(uint32_t k, MA& A, MB& B) {
  const uint32_t s = sampleOf(k);
  A = MapXX(tw_A0);
  B = Eigen::Map<const Eigen::Matrix<float, kNx, kNu, Eigen::RowMajor>>(tw_B0);
  for (int j = 0; j < TW_A_VARYING; ++j) {
    const int idx = tw_A_var_index[j];
    A(idx / kNx, idx % kNx) = tw_A_var[s][j];
  }
  for (int j = 0; j < TW_B_VARYING; ++j) {
    const int idx = tw_B_var_index[j];
    B(idx / kNu, idx % kNu) = tw_B_var[s][j];
  }
}
#endif

constexpr float kPi = 3.14159265358979323846f;

float wrapAngle(float a) {
  const float two_pi = 2.0f * kPi;
  float w = a - two_pi * __builtin_floorf((a + kPi) / two_pi);
  if (w <= -kPi) w += two_pi;
  return w;
}

bool finite(float v) { return v - v == 0.0f; }

float clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

/// sat_U in place; true when it changed u.
bool saturate(float* u) {
#if TW_HAVE_INPUT_LIMITS
  bool changed = false;
  for (int j = 0; j < kNu; ++j) {
    const float c = clampf(u[j], tw_u_limit_lo[j], tw_u_limit_hi[j]);
    if (c != u[j]) changed = true;
    u[j] = c;
  }
  return changed;
#else
  (void)u;
  return false;
#endif
}

#if TW_HAVE_REFERENCE
void fillQp(uint32_t k) {
  Qp& qp = g_state.qp;
  for (int i = 0; i < kNh; ++i) {
    const uint32_t ki = k + static_cast<uint32_t>(i);
    const int node = nodeOf(ki);
    jacobians(ki, qp.A[i], qp.B[i]);
    qp.L[i] = MapXX(tw_L[node]);
    qp.R[i] = MapUU(tw_R[node]);
#if TW_HAVE_INPUT_LIMITS
    const MapU ur = uRef(ki);
    for (int j = 0; j < kNu; ++j) {
      const float lo = tw_u_lo[node][j] - ur[j];
      const float hi = tw_u_hi[node][j] - ur[j];
      qp.ulo[i][j] = lo > tw_du_lo[node][j] ? lo : tw_du_lo[node][j];
      qp.uhi[i][j] = hi < tw_du_hi[node][j] ? hi : tw_du_hi[node][j];
    }
#endif
  }
  const int terminal_node = nodeOf(k + static_cast<uint32_t>(kNh));
  qp.P = MapXX(tw_P[terminal_node]);
#if TW_TERMINAL == TW_TERMINAL_SET
  const int r0 = tw_xf_offset[terminal_node], r1 = tw_xf_offset[terminal_node + 1];
  if (r1 > r0) {
    qp.terminal = TerminalKind::kPolytope;
    qp.n_terminal = r1 - r0;
    qp.Hf = &tw_xf_H[r0][0];
    qp.hf = &tw_xf_h[r0];
  } else {
    qp.terminal = TerminalKind::kNone;
    qp.n_terminal = 0;
    qp.Hf = nullptr;
    qp.hf = nullptr;
  }
#elif TW_TERMINAL == TW_TERMINAL_SOFT
  qp.terminal = TerminalKind::kSoftEquality;
#else
  qp.terminal = TerminalKind::kNone;
#endif
}

/// Measured scheduling coordinates outside the cell of σ(k) (wrapped coordinates compared on S¹).
bool offCell(const float* x, int node) {
  for (int s = 0; s < TW_NSCHED; ++s) {
    float v = x[tw_sched_state[s]];
    const float lo = tw_cell_lo[node][s], hi = tw_cell_hi[node][s];
    if (tw_sched_wrap[s]) {
      const float mid = 0.5f * (lo + hi);
      v = mid + wrapAngle(v - mid);
    }
    if (v < lo || v > hi) return true;
  }
  return false;
}
#endif

void clearInfo(tw_info& info) {
  info.qp_status = static_cast<uint8_t>(SolveStatus::kInvalidInput);
  info.saturated = 0;
  info.input_error_clamped = 0;
  info.off_cell = 0;
  info.iterations = 0;
  info.node_id = -1;
  info.objective = 0.0f;
  for (float& v : info.xbar0) v = 0.0f;
  for (float& v : info.ubar0) v = 0.0f;
}

}  // namespace

extern "C" int tw_init(void) {
  State& s = g_state;
  s.initialised = false;
  s.have_previous = false;
  clearInfo(s.info);
#if !TW_HAVE_REFERENCE
  return TW_INIT_NO_REFERENCE;
#else
  // Tables: node indices in range, row offsets increasing and within the capacity.
  for (int k = 0; k < TW_SAMPLES; ++k)
    if (tw_ref_node[k] >= TW_NODES) return TW_INIT_BAD_TABLES;
  for (int i = 0; i < TW_NODES; ++i) {
    if (tw_xf_offset[i + 1] < tw_xf_offset[i] || tw_xf_offset[i + 1] - tw_xf_offset[i] > kNcf) return TW_INIT_BAD_TABLES;
    if (tw_succ_offset[i + 1] < tw_succ_offset[i]) return TW_INIT_BAD_TABLES;
  }
  // Walk: every consecutive pair an edge of the design graph (as runtime::checkWalk).
  for (int k = 1; k < TW_SAMPLES; ++k) {
    const int from = tw_ref_node[k - 1], to = tw_ref_node[k];
    bool edge = false;
    for (int j = tw_succ_offset[from]; j < tw_succ_offset[from + 1]; ++j) edge = edge || tw_succ[j] == to;
    if (!edge) return TW_INIT_BAD_WALK;
  }
  QpDims dims;
  dims.nx = kNx;
  dims.nu = kNu;
  dims.horizon = kNh;
  dims.start_capacity = kNc0;
  dims.terminal_capacity = kNcf;
  QpSettings settings;
  settings.max_iterations = TW_MAX_ITERATIONS;
  settings.tolerance = TW_TOLERANCE;
  s.qp.resize(dims);
  s.solver.setup(dims, settings);
  // Constant parts of the QP: ΔX₋ at every node of the horizon, the tube start Z_x, soft weights.
  const MapX xlo(tw_x_lo), xhi(tw_x_hi);
  for (int i = 0; i <= kNh; ++i) {
    s.qp.xlo[i] = xlo;
    s.qp.xhi[i] = xhi;
  }
#if TW_TUBE_START_POLYTOPE
  s.qp.start = StartKind::kPolytope;  // Δx − x̄_0 ∈ Z_x  ⇔  (−H_Z)(x̄_0 − Δx) ≤ h_Z
  s.qp.n_start = TW_NZ;
  s.qp.H0 = &tw_z_H[0][0];
  s.qp.h0 = tw_z_h;
  s.qp.start_sign = -1.0f;
#else
  s.qp.start = StartKind::kFixed;
#endif
#if TW_TERMINAL == TW_TERMINAL_SOFT
  s.qp.zl.setConstant(TW_SOFT_L1);
  s.qp.zq.setConstant(2.0f * TW_SOFT_L2);  // ρ₂ s² = ½ (2ρ₂) s²
#endif
  s.initialised = true;
  return TW_INIT_OK;
#endif
}

extern "C" void tw_reset(void) { g_state.have_previous = false; }

extern "C" const tw_info* tw_last_info(void) { return &g_state.info; }

extern "C" tw_status tw_step(const float x_meas[TW_NX], uint32_t k, float u[TW_NU]) {
  State& s = g_state;
  tw_info& info = s.info;
  clearInfo(info);
#if !TW_HAVE_REFERENCE
  (void)x_meas;
  (void)k;
  for (int j = 0; j < kNu; ++j) u[j] = 0.0f;
  return TW_NOT_INITIALISED;
#else
  const MapU ur = uRef(k);
  const int node = nodeOf(k);
  info.node_id = tw_node_id[node];
  bool measured = true;
  for (int i = 0; i < kNx; ++i) measured = measured && finite(x_meas[i]);
  if (!s.initialised || !measured) {
    // Feedforward only: nothing of x enters the controller's state.
    for (int j = 0; j < kNu; ++j) u[j] = ur[j];
    info.saturated = saturate(u) ? 1 : 0;
    s.have_previous = false;
    return s.initialised ? TW_INVALID_MEASUREMENT : TW_NOT_INITIALISED;
  }
  const MapX xr = xRef(k);
  for (int i = 0; i < kNx; ++i) {
    const float d = x_meas[i] - xr[i];
    s.dx[i] = tw_angle_state[i] ? wrapAngle(d) : d;
  }
  info.off_cell = offCell(x_meas, node) ? 1 : 0;
  fillQp(k);
#if TW_TUBE_START_POLYTOPE
  s.qp.e0 = s.dx;
#else
  s.qp.x0_fixed = s.dx;
#endif
  WarmStart warm = WarmStart::kCold;
  if (s.have_previous) {
    if (k == s.previous_k + 1u)
      warm = WarmStart::kShifted;
    else if (k == s.previous_k)
      warm = WarmStart::kPrevious;
  }
  const SolveStatus st = s.solver.solve(s.qp, warm);
  info.qp_status = static_cast<uint8_t>(st);
  info.iterations = static_cast<int16_t>(s.solver.info().iterations);
  const MapUX K(tw_K[node]);
  bool usable = isUsable(st);
  if (usable) {
    const auto& sol = s.solver.solution();
    s.e = s.dx - sol.x[0];
    s.ke.noalias() = K * s.e;
    for (int j = 0; j < kNu; ++j) {
      u[j] = ur[j] + sol.u[0][j] - s.ke[j];
      usable = usable && finite(u[j]);
    }
  }
  if (usable) {
    const auto& sol = s.solver.solution();
    for (int i = 0; i < kNx; ++i) info.xbar0[i] = sol.x[0][i];
    for (int j = 0; j < kNu; ++j) info.ubar0[j] = sol.u[0][j];
    info.objective = static_cast<float>(s.solver.info().objective);
    s.have_previous = true;
    s.previous_k = k;
    info.saturated = saturate(u) ? 1 : 0;
    return st == SolveStatus::kSolved ? TW_OPTIMAL : TW_SUBOPTIMAL;
  }
  // Auxiliary law u_ref − K Δx, clamped to u_ref ⊕ ΔU first, then to U.
  s.ke.noalias() = K * s.dx;
  for (int j = 0; j < kNu; ++j) {
    const float raw = ur[j] - s.ke[j];
    float v = clampf(raw, ur[j] + tw_du_fallback_lo[j], ur[j] + tw_du_fallback_hi[j]);
    if (v != raw) info.input_error_clamped = 1;
#if TW_HAVE_INPUT_LIMITS
    if (raw < tw_u_limit_lo[j] || raw > tw_u_limit_hi[j]) info.saturated = 1;
    v = clampf(v, tw_u_limit_lo[j], tw_u_limit_hi[j]);
#endif
    u[j] = v;
  }
  s.have_previous = false;
  return TW_FALLBACK;
#endif
}
