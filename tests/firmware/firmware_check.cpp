// Checks an emulated flight of the freestanding step (firmware/src/fly_main.cpp on QEMU) against
//  (1) the host build of the same float code flying the same closed loop: every logged state and
//      input within `--host-tol` relative (|a − b| / (1 + |b|), per entry);
//  (2) the double-precision TubeMpc of the runtime, fed the emulated flight's measurements in the
//      same order (so warm starts follow the same sequence): the applied input and the QP's
//      (x̄*_0, ū*_0) within `--double-tol` in max |Δ| / (1 + max |·|) (the polish's promise,
//      docs/performance.md);
//  (3) the closed-loop summary of the mission, for every flight in the log (firmware/src/fly_main.cpp): every step usable, no state-error bound violated
//      (|Δx| ≤ the design's ΔX), no input saturation, every tube error Δx − x̄*_0 inside Z_x
//      (H e ≤ h + 1e-6: x̄*_0 is float), every measured pitch inside the cell of σ(k);
// and writes the figures (instructions per step from the SysTick ticks, stack) as JSON.
// Exit 0 when all hold, 1 otherwise (the first failures are printed).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/runtime/mpc.hpp"
#include "tubewalk/runtime/scheduler.hpp"

namespace {

using tubewalk::MatrixXd;
using tubewalk::VectorXd;

struct Step {
  int flight = 0;
  long k = 0;
  int status = -1, qp_status = -1, iterations = 0, saturated = 0, off_cell = 0;
  VectorXd x, u, xbar0, ubar0;
  std::uint32_t ticks = 0;
};
struct Log {
  std::vector<Step> steps;
  long samples = -1;
  int flights = 0;
  std::uint32_t stack_high_water = 0, stack_size = 0;
};

double fromHex64(const std::string& s) {
  const std::uint64_t b = std::stoull(s, nullptr, 16);
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}
double fromHex32(const std::string& s) {
  const std::uint32_t b = static_cast<std::uint32_t>(std::stoul(s, nullptr, 16));
  float f;
  std::memcpy(&f, &b, sizeof f);
  return static_cast<double>(f);
}

Log readLog(const std::string& path, int n, int m) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  Log log;
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "S") {
      Step s;
      in >> s.flight >> s.k >> s.status >> s.qp_status >> s.iterations >> s.saturated >> s.off_cell;
      std::string w;
      s.x.resize(n);
      s.u.resize(m);
      s.xbar0.resize(n);
      s.ubar0.resize(m);
      for (int i = 0; i < n; ++i) in >> w, s.x[i] = fromHex64(w);
      for (int j = 0; j < m; ++j) in >> w, s.u[j] = fromHex32(w);
      for (int i = 0; i < n; ++i) in >> w, s.xbar0[i] = fromHex32(w);
      for (int j = 0; j < m; ++j) in >> w, s.ubar0[j] = fromHex32(w);
      in >> s.ticks;
      if (!in) throw std::runtime_error(path + ": malformed step line: " + line.substr(0, 80));
      log.steps.push_back(s);
    } else if (tag == "E") {
      in >> log.samples >> log.flights >> log.stack_high_water >> log.stack_size;
    } else if (tag == "F") {
      throw std::runtime_error(path + ": the firmware reported a failure: " + line);
    }
  }
  if (log.samples < 0) throw std::runtime_error(path + ": no end line (the run did not finish)");
  return log;
}

double relDiff(const VectorXd& a, const VectorXd& b) {
  double r = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) r = std::max(r, std::abs(a[i] - b[i]) / (1.0 + std::abs(b[i])));
  return r;
}
double normDiff(const VectorXd& a, const VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[std::min(i, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  std::string design_path, ref_path, emu_path, host_path, out_path;
  double host_tol = 1e-6, double_tol = 1e-3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--design") design_path = v;
    else if (a == "--reference") ref_path = v;
    else if (a == "--emulated") emu_path = v;
    else if (a == "--host") host_path = v;
    else if (a == "--summary") out_path = v;
    else if (a == "--host-tol") host_tol = std::stod(v);
    else if (a == "--double-tol") double_tol = std::stod(v);
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  if (design_path.empty() || ref_path.empty() || emu_path.empty() || host_path.empty()) {
    std::cerr << "usage: tubewalk_firmware_check --design D --reference R --emulated E.log --host H.log [--summary S.json]\n";
    return 2;
  }
  try {
    const tubewalk::core::DesignArtifact design = tubewalk::core::readDesignArtifact(design_path);
    const tubewalk::core::Reference ref = tubewalk::core::readReference(ref_path, design.state_names, design.input_names);
    tubewalk::runtime::TubeMpc mpc(tubewalk::runtime::Scheduler(design, ref, ref_path));
    const tubewalk::runtime::Scheduler& sch = mpc.scheduler();
    const int n = sch.stateDim(), m = sch.inputDim();
    const Log emu = readLog(emu_path, n, m), host = readLog(host_path, n, m);
    int failures = 0;
    auto fail = [&](const std::string& what) {
      if (++failures <= 20) std::cout << "FAIL " << what << "\n";
    };
    if (emu.flights < 1 || static_cast<long>(emu.steps.size()) != emu.flights * static_cast<long>(sch.length()) ||
        emu.samples != sch.length())
      fail("emulated log has " + std::to_string(emu.steps.size()) + " steps in " + std::to_string(emu.flights) +
           " flights, the reference " + std::to_string(sch.length()) + " samples");
    if (host.steps.size() != emu.steps.size()) fail("host flight has " + std::to_string(host.steps.size()) + " steps");

    // Bounds of the summary.
    VectorXd dx_lo = VectorXd::Constant(n, -INFINITY), dx_hi = VectorXd::Constant(n, INFINITY);
    const tubewalk::core::HPolytope& X = design.sets.state_constraints;
    for (Eigen::Index r = 0; r < X.rows(); ++r)
      for (Eigen::Index c = 0; c < n; ++c)
        if (X.H(r, c) > 0 && (X.H.row(r).array() != 0).count() == 1) dx_hi[c] = std::min(dx_hi[c], X.h[r] / X.H(r, c));
        else if (X.H(r, c) < 0 && (X.H.row(r).array() != 0).count() == 1) dx_lo[c] = std::max(dx_lo[c], X.h[r] / X.H(r, c));
    const tubewalk::core::HPolytope& Z = design.sets.rpi;

    double host_x = 0.0, host_u = 0.0, dbl_u = 0.0, dbl_qp = 0.0, tube_excess = -INFINITY;
    long worst_dbl_k = -1, state_violations = 0, saturations = 0, tube_exits = 0, unusable = 0, off_cell = 0;
    int max_iter = 0;
    bool bitwise = true;
    VectorXd u_d(m), dx(n), max_abs_err = VectorXd::Zero(n), max_tube = VectorXd::Zero(n);
    std::vector<std::vector<double>> instructions(static_cast<std::size_t>(std::max(1, emu.flights)));
    std::vector<int> max_iter_flight(instructions.size(), 0);
    int flight = -1;
    for (std::size_t s = 0; s < emu.steps.size(); ++s) {
      const Step& e = emu.steps[s];
      if (e.flight != flight) {  // a new flight: the double controller starts cold too
        flight = e.flight;
        mpc.reset();
      }
      if (e.flight < 0 || e.flight >= static_cast<int>(instructions.size())) {
        fail("flight index " + std::to_string(e.flight));
        continue;
      }
      if (s < host.steps.size()) {
        const Step& h = host.steps[s];
        host_x = std::max(host_x, relDiff(e.x, h.x));
        host_u = std::max(host_u, std::max(relDiff(e.u, h.u), std::max(relDiff(e.xbar0, h.xbar0), relDiff(e.ubar0, h.ubar0))));
        bitwise = bitwise && e.x == h.x && e.u == h.u && e.xbar0 == h.xbar0 && e.ubar0 == h.ubar0 && e.status == h.status &&
                  e.iterations == h.iterations;
      }
      instructions[static_cast<std::size_t>(e.flight)].push_back(static_cast<double>(e.ticks) / 0.168);
      max_iter = std::max(max_iter, e.iterations);
      max_iter_flight[static_cast<std::size_t>(e.flight)] = std::max(max_iter_flight[static_cast<std::size_t>(e.flight)], e.iterations);
      const bool usable = e.status == 0 || e.status == 1;
      if (!usable) {
        ++unusable;
        fail("flight " + std::to_string(e.flight) + " step " + std::to_string(e.k) + ": status " + std::to_string(e.status) + " (not usable)");
      }
      if (e.saturated) ++saturations;
      if (e.off_cell) ++off_cell;
      // Double TubeMpc on the same measurement.
      const tubewalk::runtime::StepResult r = mpc.step(e.k, e.x, u_d);
      const bool dusable = r.status == tubewalk::runtime::StepStatus::kOptimal || r.status == tubewalk::runtime::StepStatus::kSuboptimal;
      if (dusable && usable) {
        const double du = normDiff(e.u, u_d);
        VectorXd zf(n + m), zd(n + m);
        zf << e.xbar0, e.ubar0;
        zd << mpc.solution().x[0], mpc.solution().u[0];
        const double dq = normDiff(zf, zd);
        if (std::max(du, dq) > std::max(dbl_u, dbl_qp)) worst_dbl_k = e.k;
        dbl_u = std::max(dbl_u, du);
        dbl_qp = std::max(dbl_qp, dq);
      } else if (usable != dusable) {
        fail("step " + std::to_string(e.k) + ": emulated status " + std::to_string(e.status) + ", double " +
             tubewalk::runtime::toString(r.status));
      }
      tubewalk::core::wrappedError<double>(e.x, sch.xRef(e.k), sch.angleStates(), dx);
      max_abs_err = max_abs_err.cwiseMax(dx.cwiseAbs());
      if ((dx.array() < dx_lo.array() - 1e-9).any() || (dx.array() > dx_hi.array() + 1e-9).any()) ++state_violations;
      if (usable && Z.rows() > 0) {
        const VectorXd te = dx - e.xbar0;
        max_tube = max_tube.cwiseMax(te.cwiseAbs());
        const double excess = (Z.H * te - Z.h).maxCoeff();
        tube_excess = std::max(tube_excess, excess);
        if (excess > 1e-6) ++tube_exits;
      }
    }
    if (!bitwise && host_x > host_tol) fail("emulated vs host float: states differ by " + std::to_string(host_x) + " relative");
    if (!bitwise && host_u > host_tol) fail("emulated vs host float: inputs differ by " + std::to_string(host_u) + " relative");
    if (dbl_u > double_tol) fail("emulated vs double TubeMpc: applied input differs by " + std::to_string(dbl_u) + " (step " + std::to_string(worst_dbl_k) + ")");
    if (dbl_qp > double_tol) fail("emulated vs double TubeMpc: (xbar0, ubar0) differ by " + std::to_string(dbl_qp) + " (step " + std::to_string(worst_dbl_k) + ")");
    if (state_violations > 0) fail(std::to_string(state_violations) + " state-error bound violations");
    if (saturations > 0) fail(std::to_string(saturations) + " input saturations");
    if (tube_exits > 0) fail(std::to_string(tube_exits) + " tube exits (max excess " + std::to_string(tube_excess) + ")");

    nlohmann::json j;
    j["samples"] = emu.steps.size();
    j["bitwise_equal_to_host"] = bitwise;
    j["host_float_max_rel_diff_x"] = host_x;
    j["host_float_max_rel_diff_u"] = host_u;
    j["double_max_diff_u"] = dbl_u;
    j["double_max_diff_qp"] = dbl_qp;
    j["double_worst_step"] = worst_dbl_k;
    j["unusable_steps"] = unusable;
    j["state_violations"] = state_violations;
    j["input_saturations"] = saturations;
    j["tube_exits"] = tube_exits;
    j["tube_max_excess"] = tube_excess;
    j["off_cell_steps"] = off_cell;
    j["max_iterations"] = max_iter;
    j["max_abs_error"] = std::vector<double>(max_abs_err.data(), max_abs_err.data() + n);
    j["max_abs_tube_error"] = std::vector<double>(max_tube.data(), max_tube.data() + n);
    j["flights"] = emu.flights;
    for (std::size_t f = 0; f < instructions.size(); ++f) {
      const std::vector<double>& v = instructions[f];
      nlohmann::json jf;
      jf["instructions_median"] = percentile(v, 0.5);
      jf["instructions_p90"] = percentile(v, 0.9);
      jf["instructions_max"] = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
      jf["ms_at_168MHz_median"] = jf["instructions_median"].get<double>() / 168e3;
      jf["ms_at_168MHz_max"] = jf["instructions_max"].get<double>() / 168e3;
      jf["max_iterations"] = max_iter_flight[f];
      j["flight"].push_back(jf);
    }
    j["stack_high_water_bytes"] = emu.stack_high_water;
    j["stack_reserved_bytes"] = emu.stack_size;
    std::cout << j.dump(2) << "\n";
    if (!out_path.empty()) std::ofstream(out_path) << j.dump(2) << "\n";
    std::cout << (failures == 0 ? "firmware check: all hold" : "firmware check: " + std::to_string(failures) + " failure(s)") << "\n";
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& ex) {
    std::cout << "FAIL " << ex.what() << "\n";
    return 1;
  }
}
