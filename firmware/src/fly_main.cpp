// Emulated flight (docs/onboard.md): the freestanding step (tw.h) flies the exported reference
// against a plant that runs on the same chip: the CrazyFlie longitudinal model (SPEC §1) in double
// precision, classical RK4 with 10 sub-steps per sample, input saturation to U and a uniform
// per-sample disturbance in D = ±1e-4 on the physical states (0 on ∫z), drawn from xorshift64*
// with a fixed seed (the certified problem's bounds.disturbance, examples/problems/
// crazyflie_forward_tube.yaml). Two flights: 0 starts at x_ref(0) (the mission: its QPs are
// solved by the solver's screening phase, the error staying inside Z_x), 1 starts off the
// reference by Δx = −0.03 m, Δz = +0.022 m (outside Z_x: the first steps run the full interior
// point and the polish; the plant-corrected design's tightened set is thin, and −0.04/+0.03 is
// outside the QP's feasible set, decision 106), with tw_reset() between. One log line per sample goes to stdout
// (semihosting on the chip):
//   S flight k status qp_status iterations saturated off_cell x[n] (double, hex bits) u[m] x̄0[n]
//     ū0[m] (float, hex bits) systick_ticks
// then `E samples flights stack_high_water stack_size`. The same file builds on the host (tests/firmware)
// against the same generated tables; tests/firmware/firmware_check.cpp reads both logs.
#include <stdint.h>
#include <string.h>

#include <cmath>

#include "firmware.h"
#include "tubewalk/onboard/tw.h"

#if defined(__arm__)
#define SYST_CSR (*reinterpret_cast<volatile uint32_t*>(0xE000E010u))
#define SYST_RVR (*reinterpret_cast<volatile uint32_t*>(0xE000E014u))
#define SYST_CVR (*reinterpret_cast<volatile uint32_t*>(0xE000E018u))
static void ticksStart() {
  SYST_RVR = 0x00FFFFFFu;
  SYST_CVR = 0u;
  SYST_CSR = 5u;  // processor clock, enabled, no interrupt
}
static uint32_t ticksNow() { return SYST_CVR; }
static uint32_t ticksSince(uint32_t t0) { return (t0 - ticksNow()) & 0x00FFFFFFu; }  // down-counter
#else
#include <stdio.h>
extern "C" uint32_t fw_stack_high_water(void) { return 0; }
extern "C" uint32_t fw_stack_size(void) { return 0; }
extern "C" void fw_write(const char* text, uint32_t length) { fwrite(text, 1, length, stdout); }
static void ticksStart() {}
static uint32_t ticksNow() { return 0; }
static uint32_t ticksSince(uint32_t) { return 0; }
#endif

namespace {

static_assert(TW_NX == 6 && TW_NU == 2, "the on-chip plant is the CrazyFlie longitudinal model (6 states, 2 inputs)");

char g_line[512];
int g_len = 0;

void put(const char* s) {
  while (*s != '\0' && g_len < static_cast<int>(sizeof g_line) - 1) g_line[g_len++] = *s++;
}
void putHex(uint64_t v, int digits) {
  char buf[20];
  for (int i = digits - 1; i >= 0; --i) {
    buf[i] = "0123456789abcdef"[v & 0xFu];
    v >>= 4;
  }
  buf[digits] = '\0';
  put(" ");
  put(buf);
}
void putUint(uint32_t v) {
  char buf[12];
  int i = 11;
  buf[i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  put(" ");
  put(buf + i);
}
void putFloat(float f) {
  uint32_t b;
  memcpy(&b, &f, sizeof b);
  putHex(b, 8);
}
void putDouble(double d) {
  uint64_t b;
  memcpy(&b, &d, sizeof b);
  putHex(b, 16);
}
void flush() {
  put("\n");
  fw_write(g_line, static_cast<uint32_t>(g_len));
  g_len = 0;
}

uint64_t g_rng = 0x9E3779B97F4A7C15ull;
double uniform() {  // xorshift64*, in [−1, 1)
  g_rng ^= g_rng >> 12;
  g_rng ^= g_rng << 25;
  g_rng ^= g_rng >> 27;
  const uint64_t r = g_rng * 2685821657736338717ull;
  return static_cast<double>(r >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

constexpr double kMass = TW_MODEL_PARAM_MASS, kGravity = TW_MODEL_PARAM_GRAVITY, kCoriolis = TW_MODEL_PARAM_CORIOLIS;

void rhs(const double* x, const double* u, double* f) {
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  f[0] = x[3] * c + x[4] * s;
  f[1] = -x[3] * s + x[4] * c;
  f[2] = u[1];
  f[3] = kGravity * s - kCoriolis * u[1] * x[4];
  f[4] = u[0] / kMass - kGravity * c + kCoriolis * u[1] * x[3];
  f[5] = x[1];
}

void plantStep(double* x, const double* u) {
  constexpr int kSub = 10;
  const double h = static_cast<double>(TW_SAMPLE_TIME) / kSub;
  double k1[6], k2[6], k3[6], k4[6], y[6];
  for (int s = 0; s < kSub; ++s) {
    rhs(x, u, k1);
    for (int i = 0; i < 6; ++i) y[i] = x[i] + 0.5 * h * k1[i];
    rhs(y, u, k2);
    for (int i = 0; i < 6; ++i) y[i] = x[i] + 0.5 * h * k2[i];
    rhs(y, u, k3);
    for (int i = 0; i < 6; ++i) y[i] = x[i] + h * k3[i];
    rhs(y, u, k4);
    for (int i = 0; i < 6; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  constexpr double kD[6] = {1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 0.0};
  for (int i = 0; i < 6; ++i) x[i] += kD[i] * uniform();
}

}  // namespace

int main() {
  const int init = tw_init();
  if (init != TW_INIT_OK) {
    put("F tw_init");
    putUint(static_cast<uint32_t>(-init));
    flush();
    return 2;
  }
  constexpr int kFlights = 2;
  constexpr double kOffset[kFlights][TW_NX] = {{0, 0, 0, 0, 0, 0}, {-0.03, 0.022, 0, 0, 0, 0}};
  ticksStart();
  for (int flight = 0; flight < kFlights; ++flight) {
    tw_reset();
    double x[TW_NX];
    for (int i = 0; i < TW_NX; ++i) x[i] = static_cast<double>(tw_ref_x[0][i]) + kOffset[flight][i];
    for (uint32_t k = 0; k < static_cast<uint32_t>(TW_SAMPLES); ++k) {
      float xm[TW_NX], u[TW_NU];
      for (int i = 0; i < TW_NX; ++i) xm[i] = static_cast<float>(x[i]);
      const uint32_t t0 = ticksNow();
      const tw_status st = tw_step(xm, k, u);
      const uint32_t ticks = ticksSince(t0);
      const tw_info* info = tw_last_info();
      put("S");
      putUint(static_cast<uint32_t>(flight));
      putUint(k);
      putUint(static_cast<uint32_t>(st));
      putUint(info->qp_status);
      putUint(static_cast<uint32_t>(info->iterations));
      putUint(info->saturated);
      putUint(info->off_cell);
      for (int i = 0; i < TW_NX; ++i) putDouble(x[i]);
      for (int j = 0; j < TW_NU; ++j) putFloat(u[j]);
      for (int i = 0; i < TW_NX; ++i) putFloat(info->xbar0[i]);
      for (int j = 0; j < TW_NU; ++j) putFloat(info->ubar0[j]);
      putUint(ticks);
      flush();
      double ua[TW_NU];
      for (int j = 0; j < TW_NU; ++j) {
        const double v = static_cast<double>(u[j]);
        const double lo = static_cast<double>(tw_u_limit_lo[j]), hi = static_cast<double>(tw_u_limit_hi[j]);
        ua[j] = v < lo ? lo : (v > hi ? hi : v);
      }
      plantStep(x, ua);
    }
  }
  put("E");
  putUint(static_cast<uint32_t>(TW_SAMPLES));
  putUint(static_cast<uint32_t>(kFlights));
  putUint(fw_stack_high_water());
  putUint(fw_stack_size());
  flush();
  return 0;
}
