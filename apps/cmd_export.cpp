// `tubewalk export DESIGN.json [--reference REF.csv] --out DIR`: the design (and optionally a
// reference with its walk) as C tables for the freestanding step (runtime/onboard, tw.h):
// DIR/tw_design.h (sizes, settings, units, declarations) and DIR/tw_design.c (static const float
// tables in flash). Format: docs/export-format.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "commands.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/output_dir.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/runtime/scheduler.hpp"

namespace tubewalk::apps {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kExportFormatVersion = 1;

struct ExportOptions {
  std::string design;
  std::string reference;
  std::string out;
  bool quiet = false;
};

/// The temporary copy of an --out directory gets the time stamps of the files it copied
/// (std::filesystem::copy does not keep them).
void keepTimeStamps(const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(from, ec)) return;
  for (auto it = fs::recursive_directory_iterator(from, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec) || it->is_symlink(ec)) continue;
    const fs::path copy = fs::path(to) / fs::relative(it->path(), from, ec);
    std::error_code tec;
    const auto t = fs::last_write_time(it->path(), tec);
    if (!tec) fs::last_write_time(copy, t, tec);
  }
}

/// Float literal that round-trips the float nearest to v (±INFINITY for infinite v).
std::string flt(double v) {
  if (std::isinf(v)) return v > 0 ? "INFINITY" : "-INFINITY";
  if (std::isnan(v)) throw InputError("table entry", "nan", "exported tables must be finite or infinite bounds");
  const float f = static_cast<float>(v);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s + "f";
}

std::string cString(const std::string& s) {
  std::string r = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') r += '\\';
    r += c;
  }
  return r + "\"";
}

/// Upper-case C identifier part of a parameter name.
std::string macroName(const std::string& s) {
  std::string r;
  for (const char c : s) r += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : '_';
  return r;
}

/// "{a, b, c}" of the row-major entries of M.
std::string rowMajor(const MatrixXd& M) {
  std::string s = "{";
  for (Index r = 0; r < M.rows(); ++r)
    for (Index c = 0; c < M.cols(); ++c) s += (r + c > 0 ? ", " : "") + flt(M(r, c));
  return s + "}";
}
std::string vec(const VectorXd& v) {
  std::string s = "{";
  for (Index i = 0; i < v.size(); ++i) s += (i > 0 ? ", " : "") + flt(v[i]);
  return s + "}";
}
template <class T>
std::string ints(const std::vector<T>& v) {
  std::string s = "{";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i > 0 ? ", " : "") + std::to_string(v[i]);
  if (v.empty()) s += "0";
  return s + "}";
}

/// Box bounds of a polytope whose rows are ±c e_j (the QP's state constraints); InputError otherwise.
void boxOf(const core::HPolytope& p, int n, const std::string& field, VectorXd& lo, VectorXd& hi) {
  lo = VectorXd::Constant(n, -kInf);
  hi = VectorXd::Constant(n, kInf);
  for (Index r = 0; r < p.rows(); ++r) {
    Index j = -1;
    int nonzero = 0;
    for (Index c = 0; c < p.dim(); ++c)
      if (p.H(r, c) != 0.0) {
        ++nonzero;
        j = c;
      }
    if (nonzero != 1)
      throw InputError(field + ".H[" + std::to_string(r) + "]", std::to_string(nonzero) + " non-zero entries",
                       "must be a box row (one non-zero): the exported QP takes box state constraints");
    const double b = p.h[r] / p.H(r, j);
    if (p.H(r, j) > 0.0)
      hi[j] = std::min(hi[j], b);
    else
      lo[j] = std::max(lo[j], b);
  }
}

void run(const ExportOptions& o, CommandContext& ctx) {
  const core::DesignArtifact d = core::readDesignArtifact(o.design);
  const std::string src = o.design;
  if (!d.feasible) throw InputError("feasible", "false", "only a feasible design (LMI certificate holds) can be exported", src);
  const core::TubeSets& sets = d.sets;
  if (!sets.computed || sets.tightened_state.rows() == 0)
    throw InputError("sets", sets.computed ? "no tightened_state" : "not computed",
                     "the export needs the design's tube sets (ΔX₋, Z_x, margins): design without --no-sets", src);
  // Per-node tubes (decision 134): the firmware's tables hold one Z_x and one ΔX₋, and its flash
  // has no room for per-node offsets and boxes; refused rather than exported as the envelope.
  if (sets.tube == "per_node")
    throw InputError("sets.tube", "per_node",
                     "the firmware export takes one common tube: re-design the problem with `sets: {tube: common}` "
                     "(the default) and export that design",
                     src);
  std::map<std::string, double> params(d.model_parameters.begin(), d.model_parameters.end());
  const std::shared_ptr<const core::ContinuousModel> model = core::makeModel(d.model, params);
  const int n = model->stateDim(), m = model->inputDim(), N = d.mpc.horizon;
  const int nodes = static_cast<int>(d.nodes.size());
  const int nsched = static_cast<int>(d.scheduling_states.size());

  // Node tables.
  std::vector<int> xf_offset{0}, succ_offset{0}, succ;
  std::map<int, int> index_of;
  for (int i = 0; i < nodes; ++i) index_of[d.nodes[static_cast<std::size_t>(i)].id] = i;
  int xf_max = 0;
  for (const auto& nd : d.nodes) {
    if (nd.terminal_set.rows() > 0 && nd.terminal_set.dim() != n)
      throw InputError("nodes[" + std::to_string(nd.id) + "].terminal_set", std::to_string(nd.terminal_set.dim()) + " columns",
                       "must have n columns", src);
    xf_offset.push_back(xf_offset.back() + static_cast<int>(nd.terminal_set.rows()));
    xf_max = std::max(xf_max, static_cast<int>(nd.terminal_set.rows()));
    for (const int s : nd.successors) {
      if (!index_of.count(s))
        throw InputError("nodes[" + std::to_string(nd.id) + "].successors", std::to_string(s), "is not a node of the design", src);
      succ.push_back(index_of[s]);
    }
    succ_offset.push_back(static_cast<int>(succ.size()));
  }
  VectorXd x_lo, x_hi;
  boxOf(sets.tightened_state, n, "sets.tightened_state", x_lo, x_hi);
  const bool have_u = sets.input_limits.dim() == m;
  const bool tube_start = d.mpc.tube_start == core::TubeStart::kPolytope && sets.rpi.rows() > 0;
  if (tube_start && sets.rpi.dim() != n) throw InputError("sets.rpi.H", std::to_string(sets.rpi.dim()) + " columns", "must have n columns", src);
  const int nz = tube_start ? static_cast<int>(sets.rpi.rows()) : 0;

  // Optional reference: Jacobians of the design map along it (runtime::Scheduler validates the walk).
  std::unique_ptr<runtime::Scheduler> sched;
  core::Reference ref;
  if (!o.reference.empty()) {
    ref = core::readReference(o.reference, d.state_names, d.input_names);
    sched = std::make_unique<runtime::Scheduler>(d, ref, o.reference);
  }
  const int samples = sched ? sched->length() : 0;
  if (samples > 65535) throw InputError("samples", std::to_string(samples), "must be at most 65535 (uint16 walk table)", o.reference);
  std::vector<int> a_var, b_var;  // row-major indices of the entries that vary along the reference
  if (sched) {
    for (int idx = 0; idx < n * n; ++idx)
      for (int k = 1; k < samples; ++k)
        if (static_cast<float>(sched->A(k)(idx / n, idx % n)) != static_cast<float>(sched->A(0)(idx / n, idx % n))) {
          a_var.push_back(idx);
          break;
        }
    for (int idx = 0; idx < n * m; ++idx)
      for (int k = 1; k < samples; ++k)
        if (static_cast<float>(sched->B(k)(idx / m, idx % m)) != static_cast<float>(sched->B(0)(idx / m, idx % m))) {
          b_var.push_back(idx);
          break;
        }
  }

  // Written atomically, one writer at a time, like mission --out (decisions 91, 114): both files
  // go into a temporary sibling seeded with DIR's files and appear together with one rename.
  // The seed keeps every file's time stamp, and a file whose text is unchanged is not rewritten,
  // so the firmware build does not recompile for the same design.
  core::OutputDirectory od(o.out);
  keepTimeStamps(od.target(), od.path());
  const std::string hpath = od.path() + "/tw_design.h", cpath = od.path() + "/tw_design.c";
  const std::string hshown = od.target() + "/tw_design.h", cshown = od.target() + "/tw_design.c";
  std::ostringstream h, c;
  const std::string terminal = d.mpc.terminal == core::TerminalMode::kSet    ? "TW_TERMINAL_SET"
                               : d.mpc.terminal == core::TerminalMode::kSoft ? "TW_TERMINAL_SOFT"
                                                                             : "TW_TERMINAL_NONE";
  h << "/* Generated by `tubewalk export` from " << std::filesystem::path(o.design).filename().string()
    << (o.reference.empty() ? "" : " and " + std::filesystem::path(o.reference).filename().string())
    << ": do not edit (docs/export-format.md). */\n"
    << "#ifndef TW_DESIGN_H\n#define TW_DESIGN_H\n#include <stdint.h>\n\n"
    << "#define TW_EXPORT_FORMAT_VERSION " << kExportFormatVersion << "\n"
    << "#define TW_PROBLEM_HASH " << cString(d.problem_hash) << "\n"
    << "#define TW_PROBLEM_FILE " << cString(d.problem_file) << "\n"
    << "#define TW_MODEL " << cString(d.model) << "\n";
  for (const auto& [name, value] : d.model_parameters) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.17g", value);
    h << "#define TW_MODEL_PARAM_" << macroName(name) << " " << buf << "\n";
  }
  h << "#define TW_SAMPLE_TIME " << flt(d.sample_time) << " /* s */\n"
    << "#define TW_NX " << n << "\n#define TW_NU " << m << "\n#define TW_NH " << N << "\n"
    << "#define TW_NODES " << nodes << "\n#define TW_NSCHED " << nsched << "\n";
  std::string names, units;
  for (int i = 0; i < n; ++i) {
    names += (i ? ", " : "") + cString(model->states()[static_cast<std::size_t>(i)].name);
    units += (i ? ", " : "") + cString(model->states()[static_cast<std::size_t>(i)].unit);
  }
  h << "#define TW_STATE_NAMES {" << names << "}\n#define TW_STATE_UNITS {" << units << "}\n";
  names.clear();
  units.clear();
  for (int j = 0; j < m; ++j) {
    names += (j ? ", " : "") + cString(model->inputs()[static_cast<std::size_t>(j)].name);
    units += (j ? ", " : "") + cString(model->inputs()[static_cast<std::size_t>(j)].unit);
  }
  h << "#define TW_INPUT_NAMES {" << names << "}\n#define TW_INPUT_UNITS {" << units << "}\n\n"
    << "#define TW_TERMINAL_NONE 0\n#define TW_TERMINAL_SET 1\n#define TW_TERMINAL_SOFT 2\n"
    << "#define TW_TERMINAL " << terminal << "\n"
    << "#define TW_TUBE_START_POLYTOPE " << (tube_start ? 1 : 0) << "\n"
    << "#define TW_NZ " << nz << " /* rows of Z_x (tube start) */\n#define TW_NZ_CAP " << std::max(1, nz) << "\n"
    << "#define TW_XF_ROWS_CAP " << std::max(1, xf_max) << " /* max rows of one X_f */\n"
    << "#define TW_XF_TOTAL " << std::max(1, xf_offset.back()) << "\n"
    << "#define TW_SUCC_TOTAL " << std::max<std::size_t>(1, succ.size()) << "\n"
    << "#define TW_HAVE_INPUT_LIMITS " << (have_u ? 1 : 0) << "\n"
    << "#define TW_MAX_ITERATIONS " << d.mpc.max_iterations << "\n"
    // Float QP: the stationarity test is relative; 1e-4 is the float path's tolerance (qp.hpp).
    << "#define TW_TOLERANCE " << flt(std::max(d.mpc.tolerance, 1e-4)) << "\n"
    << "#define TW_SOFT_L1 " << flt(d.mpc.soft_l1) << "\n#define TW_SOFT_L2 " << flt(d.mpc.soft_l2) << "\n"
    << "#define TW_HAVE_REFERENCE " << (sched ? 1 : 0) << "\n"
    << "#define TW_SAMPLES " << std::max(1, samples) << "\n"
    << "#define TW_A_VARYING " << a_var.size() << "\n#define TW_B_VARYING " << b_var.size() << "\n"
    << "#define TW_A_VAR_CAP " << std::max<std::size_t>(1, a_var.size()) << "\n"
    << "#define TW_B_VAR_CAP " << std::max<std::size_t>(1, b_var.size()) << "\n\n"
    << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n"
    << "extern const int16_t tw_node_id[TW_NODES];\n"
    << "extern const float tw_K[TW_NODES][TW_NU * TW_NX];   /* u = u_ref - K dx, row-major */\n"
    << "extern const float tw_P[TW_NODES][TW_NX * TW_NX];   /* terminal penalty */\n"
    << "extern const float tw_L[TW_NODES][TW_NX * TW_NX];   /* stage weights */\n"
    << "extern const float tw_R[TW_NODES][TW_NU * TW_NU];\n"
    << "extern const float tw_u_lo[TW_NODES][TW_NU];        /* U tightened by the node's K Z_x margins (absolute) */\n"
    << "extern const float tw_u_hi[TW_NODES][TW_NU];\n"
    << "extern const float tw_du_lo[TW_NODES][TW_NU];       /* input_error box tightened by the margins (relative) */\n"
    << "extern const float tw_du_hi[TW_NODES][TW_NU];\n"
    << "extern const float tw_u_limit_lo[TW_NU];            /* U (absolute) */\n"
    << "extern const float tw_u_limit_hi[TW_NU];\n"
    << "extern const float tw_du_fallback_lo[TW_NU];        /* input_error box of the fallback (relative) */\n"
    << "extern const float tw_du_fallback_hi[TW_NU];\n"
    << "extern const float tw_x_lo[TW_NX];                  /* tightened state-error box (dX minus Z_x) */\n"
    << "extern const float tw_x_hi[TW_NX];\n"
    << "extern const float tw_z_H[TW_NZ_CAP][TW_NX];        /* Z_x = {e : H e <= h} */\n"
    << "extern const float tw_z_h[TW_NZ_CAP];\n"
    << "extern const uint16_t tw_xf_offset[TW_NODES + 1];   /* X_f(i) rows [offset[i], offset[i+1]) */\n"
    << "extern const float tw_xf_H[TW_XF_TOTAL][TW_NX];\n"
    << "extern const float tw_xf_h[TW_XF_TOTAL];\n"
    << "extern const uint8_t tw_angle_state[TW_NX];         /* 1: on S^1, errors wrapped */\n"
    << "extern const uint8_t tw_sched_state[TW_NSCHED > 0 ? TW_NSCHED : 1];\n"
    << "extern const uint8_t tw_sched_wrap[TW_NSCHED > 0 ? TW_NSCHED : 1];\n"
    << "extern const float tw_cell_lo[TW_NODES][TW_NSCHED > 0 ? TW_NSCHED : 1]; /* cell of each node */\n"
    << "extern const float tw_cell_hi[TW_NODES][TW_NSCHED > 0 ? TW_NSCHED : 1];\n"
    << "extern const uint16_t tw_succ_offset[TW_NODES + 1]; /* successors of i: tw_succ[offset[i] .. offset[i+1]) */\n"
    << "extern const uint16_t tw_succ[TW_SUCC_TOTAL];       /* node indices */\n"
    << "#if TW_HAVE_REFERENCE\n"
    << "extern const float tw_ref_x[TW_SAMPLES][TW_NX];\n"
    << "extern const float tw_ref_u[TW_SAMPLES][TW_NU];\n"
    << "extern const uint16_t tw_ref_node[TW_SAMPLES];      /* walk: node index per sample */\n"
    << "extern const float tw_A0[TW_NX * TW_NX];            /* A at sample 0, row-major */\n"
    << "extern const float tw_B0[TW_NX * TW_NU];\n"
    << "extern const uint16_t tw_A_var_index[TW_A_VAR_CAP]; /* row-major entries of A that vary */\n"
    << "extern const uint16_t tw_B_var_index[TW_B_VAR_CAP];\n"
    << "extern const float tw_A_var[TW_SAMPLES][TW_A_VAR_CAP];\n"
    << "extern const float tw_B_var[TW_SAMPLES][TW_B_VAR_CAP];\n"
    << "#endif\n#ifdef __cplusplus\n}\n#endif\n#endif\n";

  c << "/* Generated by `tubewalk export`: do not edit (docs/export-format.md). */\n"
    << "#include <math.h>\n#include \"tw_design.h\"\n\n";
  std::vector<int> ids;
  std::string K, P, L, R, ulo, uhi, dlo, dhi, clo, chi;
  VectorXd dfl = VectorXd::Constant(m, -kInf), dfh = VectorXd::Constant(m, kInf);
  if (sets.input_error.dim() == m) {
    dfl = sets.input_error.lower;
    dfh = sets.input_error.upper;
  }
  for (const auto& nd : d.nodes) {
    ids.push_back(nd.id);
    const std::string sep = K.empty() ? "" : ",\n  ";
    K += sep + rowMajor(nd.K);
    P += sep + rowMajor(nd.P);
    L += sep + rowMajor(nd.L);
    R += sep + rowMajor(nd.R);
    VectorXd tl = VectorXd::Zero(m), th = VectorXd::Zero(m);
    const VectorXd& t = nd.input_tightening.size() == 2 * m ? nd.input_tightening : sets.input_tightening;
    if (t.size() == 2 * m) {
      tl = t.head(m);
      th = t.tail(m);
    }
    const VectorXd ul = have_u ? VectorXd(sets.input_limits.lower + tl) : VectorXd::Constant(m, -kInf);
    const VectorXd uh = have_u ? VectorXd(sets.input_limits.upper - th) : VectorXd::Constant(m, kInf);
    ulo += sep + vec(ul);
    uhi += sep + vec(uh);
    dlo += sep + vec(sets.input_error.dim() == m ? VectorXd(dfl + tl) : dfl);
    dhi += sep + vec(sets.input_error.dim() == m ? VectorXd(dfh - th) : dfh);
    VectorXd cl(std::max(1, nsched)), ch(std::max(1, nsched));
    cl.setZero();
    ch.setZero();
    if (nsched > 0 && nd.cell.dim() == nsched) {
      cl = nd.cell.lower;
      ch = nd.cell.upper;
    }
    clo += sep + vec(cl);
    chi += sep + vec(ch);
  }
  c << "const int16_t tw_node_id[TW_NODES] = " << ints(ids) << ";\n"
    << "const float tw_K[TW_NODES][TW_NU * TW_NX] = {\n  " << K << "};\n"
    << "const float tw_P[TW_NODES][TW_NX * TW_NX] = {\n  " << P << "};\n"
    << "const float tw_L[TW_NODES][TW_NX * TW_NX] = {\n  " << L << "};\n"
    << "const float tw_R[TW_NODES][TW_NU * TW_NU] = {\n  " << R << "};\n"
    << "const float tw_u_lo[TW_NODES][TW_NU] = {" << ulo << "};\n"
    << "const float tw_u_hi[TW_NODES][TW_NU] = {" << uhi << "};\n"
    << "const float tw_du_lo[TW_NODES][TW_NU] = {" << dlo << "};\n"
    << "const float tw_du_hi[TW_NODES][TW_NU] = {" << dhi << "};\n"
    << "const float tw_u_limit_lo[TW_NU] = " << vec(have_u ? sets.input_limits.lower : VectorXd::Constant(m, -kInf)) << ";\n"
    << "const float tw_u_limit_hi[TW_NU] = " << vec(have_u ? sets.input_limits.upper : VectorXd::Constant(m, kInf)) << ";\n"
    << "const float tw_du_fallback_lo[TW_NU] = " << vec(dfl) << ";\n"
    << "const float tw_du_fallback_hi[TW_NU] = " << vec(dfh) << ";\n"
    << "const float tw_x_lo[TW_NX] = " << vec(x_lo) << ";\n"
    << "const float tw_x_hi[TW_NX] = " << vec(x_hi) << ";\n";
  std::string zH, zh;
  for (int r = 0; r < nz; ++r) {
    zH += (r ? ",\n  " : "") + rowMajor(sets.rpi.H.row(r));
    zh += (r ? ", " : "") + flt(sets.rpi.h[r]);
  }
  if (nz == 0) {
    zH = rowMajor(MatrixXd::Zero(1, n));
    zh = "0.0f";
  }
  c << "const float tw_z_H[TW_NZ_CAP][TW_NX] = {\n  " << zH << "};\n"
    << "const float tw_z_h[TW_NZ_CAP] = {" << zh << "};\n"
    << "const uint16_t tw_xf_offset[TW_NODES + 1] = " << ints(xf_offset) << ";\n";
  std::string fH, fh;
  for (const auto& nd : d.nodes)
    for (Index r = 0; r < nd.terminal_set.rows(); ++r) {
      fH += (fH.empty() ? "" : ",\n  ") + rowMajor(nd.terminal_set.H.row(r));
      fh += (fh.empty() ? "" : ", ") + flt(nd.terminal_set.h[r]);
    }
  if (fH.empty()) {
    fH = rowMajor(MatrixXd::Zero(1, n));
    fh = "0.0f";
  }
  c << "const float tw_xf_H[TW_XF_TOTAL][TW_NX] = {\n  " << fH << "};\n"
    << "const float tw_xf_h[TW_XF_TOTAL] = {" << fh << "};\n";
  std::vector<int> angle(static_cast<std::size_t>(n), 0), sstate, swrap;
  const std::vector<bool> amask = d.angle_states.size() == static_cast<std::size_t>(n) ? d.angle_states : model->angleMask();
  for (int i = 0; i < n; ++i) angle[static_cast<std::size_t>(i)] = amask[static_cast<std::size_t>(i)] ? 1 : 0;
  for (int s = 0; s < nsched; ++s) {
    sstate.push_back(d.scheduling_states[static_cast<std::size_t>(s)]);
    swrap.push_back(static_cast<std::size_t>(s) < d.scheduling_wrap.size() && d.scheduling_wrap[static_cast<std::size_t>(s)] ? 1 : 0);
  }
  c << "const uint8_t tw_angle_state[TW_NX] = " << ints(angle) << ";\n"
    << "const uint8_t tw_sched_state[TW_NSCHED > 0 ? TW_NSCHED : 1] = " << ints(sstate) << ";\n"
    << "const uint8_t tw_sched_wrap[TW_NSCHED > 0 ? TW_NSCHED : 1] = " << ints(swrap) << ";\n"
    << "const float tw_cell_lo[TW_NODES][TW_NSCHED > 0 ? TW_NSCHED : 1] = {" << clo << "};\n"
    << "const float tw_cell_hi[TW_NODES][TW_NSCHED > 0 ? TW_NSCHED : 1] = {" << chi << "};\n"
    << "const uint16_t tw_succ_offset[TW_NODES + 1] = " << ints(succ_offset) << ";\n"
    << "const uint16_t tw_succ[TW_SUCC_TOTAL] = " << ints(succ) << ";\n";
  if (sched) {
    std::string rx, ru, av, bv;
    std::vector<int> walk;
    for (int k = 0; k < samples; ++k) {
      const std::string sep = k ? ",\n  " : "";
      rx += sep + vec(sched->xRef(k));
      ru += sep + vec(sched->uRef(k));
      walk.push_back(static_cast<int>(sched->nodeIndex(k)));
      VectorXd a(std::max<std::size_t>(1, a_var.size())), b(std::max<std::size_t>(1, b_var.size()));
      a.setZero();
      b.setZero();
      for (std::size_t j = 0; j < a_var.size(); ++j) a[static_cast<Index>(j)] = sched->A(k)(a_var[j] / n, a_var[j] % n);
      for (std::size_t j = 0; j < b_var.size(); ++j) b[static_cast<Index>(j)] = sched->B(k)(b_var[j] / m, b_var[j] % m);
      av += sep + vec(a);
      bv += sep + vec(b);
    }
    c << "const float tw_ref_x[TW_SAMPLES][TW_NX] = {\n  " << rx << "};\n"
      << "const float tw_ref_u[TW_SAMPLES][TW_NU] = {\n  " << ru << "};\n"
      << "const uint16_t tw_ref_node[TW_SAMPLES] = " << ints(walk) << ";\n"
      << "const float tw_A0[TW_NX * TW_NX] = " << rowMajor(sched->A(0)) << ";\n"
      << "const float tw_B0[TW_NX * TW_NU] = " << rowMajor(sched->B(0)) << ";\n"
      << "const uint16_t tw_A_var_index[TW_A_VAR_CAP] = " << ints(a_var) << ";\n"
      << "const uint16_t tw_B_var_index[TW_B_VAR_CAP] = " << ints(b_var) << ";\n"
      << "const float tw_A_var[TW_SAMPLES][TW_A_VAR_CAP] = {\n  " << av << "};\n"
      << "const float tw_B_var[TW_SAMPLES][TW_B_VAR_CAP] = {\n  " << bv << "};\n";
  }
  for (const auto& [path, shown, text] :
       {std::tuple{hpath, hshown, h.str()}, std::tuple{cpath, cshown, c.str()}}) {
    {  // unchanged files keep their time stamps (no rebuild of the firmware for the same design)
      std::ifstream old(path);
      std::stringstream have;
      have << old.rdbuf();
      if (old && have.str() == text) continue;
    }
    std::ofstream f(path);
    f << text;
    f.close();
    if (!f) throw InputError("--out", o.out, "cannot write " + shown);
  }
  od.commit();
  if (!o.quiet)
    std::cout << "exported " << nodes << " node(s), N_H = " << N << ", Z_x " << nz << " rows, X_f max " << xf_max
              << " rows" << (sched ? ", reference " + std::to_string(samples) + " samples (A: " + std::to_string(a_var.size()) +
                                         " varying entries, B: " + std::to_string(b_var.size()) + ")"
                                   : std::string(", no reference"))
              << " to " << hshown << ", " << cshown << "\n";
  ctx.exit_code = kExitOk;
}

}  // namespace

void registerExportCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* c = app.add_subcommand("export", "the design (and a reference) as C tables for the onboard step (docs/export-format.md)");
  c->add_option("design", o->design, "design artifact (DESIGN.json)")->required()->check(CLI::ExistingFile);
  c->add_option("--reference", o->reference, "reference with its walk (REF.csv): exports x_ref, u_ref, walk and A_k, B_k")
      ->check(CLI::ExistingFile);
  c->add_option("--out", o->out, "output folder for tw_design.h and tw_design.c")->required();
  c->add_flag("-q,--quiet", o->quiet, "no summary line");
  c->callback([o, &ctx]() { run(*o, ctx); });
}

}  // namespace tubewalk::apps
