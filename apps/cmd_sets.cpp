// `tubewalk sets DESIGN.json [--plot DIR]`: the stored tube sets (rows, widths, certification)
// and 2-D projections (x–z, θ–v_f, inputs) drawn as PNG with gnuplot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/output_dir.hpp"
#include "tubewalk/design/lp_glpk.hpp"

namespace tubewalk::apps {
namespace {

using core::Box;
using core::HPolytope;

/// Vertices of the projection of S onto coordinates (a, b), from the maximisers of 2-D support
/// functions in `dirs` directions (outer polygon of the projection, exact at its vertices).
std::vector<Eigen::Vector2d> project(const HPolytope& S, Index a, Index b, core::LpSolver& lp, int dirs = 120) {
  std::vector<Eigen::Vector2d> pts;
  if (S.rows() == 0) return pts;
  for (int k = 0; k < dirs; ++k) {
    const double ang = 2.0 * M_PI * k / dirs;
    VectorXd d = VectorXd::Zero(S.dim());
    d[a] = std::cos(ang);
    d[b] = std::sin(ang);
    const core::LpResult r = lp.maximize(d, S.H, S.h);
    if (!r.optimal()) return {};
    const Eigen::Vector2d p(r.x[a], r.x[b]);
    if (pts.empty() || (pts.back() - p).norm() > 1e-12) pts.push_back(p);
  }
  if (!pts.empty()) pts.push_back(pts.front());
  return pts;
}

/// Image {M x : x ∈ S} for a 2×n M, projected the same way (support of S in Mᵀd).
std::vector<Eigen::Vector2d> imageOf(const HPolytope& S, const MatrixXd& M, core::LpSolver& lp, int dirs = 120) {
  std::vector<Eigen::Vector2d> pts;
  if (S.rows() == 0) return pts;
  for (int k = 0; k < dirs; ++k) {
    const double ang = 2.0 * M_PI * k / dirs;
    const Eigen::Vector2d d(std::cos(ang), std::sin(ang));
    const core::LpResult r = lp.maximize(M.transpose() * d, S.H, S.h);
    if (!r.optimal()) return {};
    const Eigen::Vector2d p = M * r.x;
    if (pts.empty() || (pts.back() - p).norm() > 1e-12) pts.push_back(p);
  }
  if (!pts.empty()) pts.push_back(pts.front());
  return pts;
}

std::vector<Eigen::Vector2d> boxPolygon(double x0, double x1, double y0, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
}

struct Curve {
  std::string title;
  std::vector<Eigen::Vector2d> pts;
  std::string style;
};

void writePlot(const std::filesystem::path& dir, const std::string& stem, const std::string& xl,
               const std::string& yl, const std::vector<Curve>& curves) {
  if (std::none_of(curves.begin(), curves.end(), [](const Curve& c) { return !c.pts.empty(); })) return;
  const std::filesystem::path data = dir / (stem + ".dat");
  std::ofstream f(data);
  f << std::setprecision(10);
  for (const Curve& c : curves) {
    f << "# " << c.title << "\n";
    for (const auto& p : c.pts) f << p.x() << " " << p.y() << "\n";
    f << "\n\n";
  }
  f.close();
  // Names relative to DIR and gnuplot run in DIR: the directory is written as a temporary
  // sibling and renamed into place (decision 114), so the script must not name the temporary path.
  std::ofstream g(dir / (stem + ".gp"));
  g << "set terminal pngcairo size 900,700 noenhanced\nset output '" << stem << ".png'\n"
    << "set xlabel '" << xl << "'\nset ylabel '" << yl << "'\nset grid\nset key outside right\n"
    << "set title '" << stem << "'\nplot ";
  bool first = true;
  for (std::size_t k = 0; k < curves.size(); ++k) {
    if (curves[k].pts.empty()) continue;
    g << (first ? "" : ", ") << "'" << stem << ".dat' index " << k << " with lines " << curves[k].style
      << " title '" << curves[k].title << "'";
    first = false;
  }
  g << "\n";
  g.close();
  std::string quoted_dir = "'";
  for (const char ch : dir.string()) quoted_dir += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  quoted_dir += "'";
  const std::string cmd = "cd " + quoted_dir + " && gnuplot '" + stem + ".gp' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) throw std::runtime_error("cannot run gnuplot");
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int rc = pclose(p);
  if (rc != 0) throw std::runtime_error("gnuplot failed for " + stem + ": " + out);
}

std::string label(const core::DesignArtifact& d, Index i) {
  return static_cast<std::size_t>(i) < d.state_names.size() ? d.state_names[static_cast<std::size_t>(i)]
                                                            : "x" + std::to_string(i);
}
std::string ulabel(const core::DesignArtifact& d, Index i) {
  return static_cast<std::size_t>(i) < d.input_names.size() ? d.input_names[static_cast<std::size_t>(i)]
                                                            : "u" + std::to_string(i);
}

Index stateIndex(const core::DesignArtifact& d, const std::string& name, Index fallback) {
  for (std::size_t k = 0; k < d.state_names.size(); ++k)
    if (d.state_names[k] == name) return static_cast<Index>(k);
  return fallback;
}

void plotStatePair(const core::DesignArtifact& d, Index a, Index b, const std::filesystem::path& dir,
                   core::LpSolver& lp) {
  const auto& s = d.sets;
  std::vector<Curve> cs;
  if (s.state_constraints.rows() > 0) cs.push_back({"dX", project(s.state_constraints, a, b, lp, 8), "lw 2 lc rgb 'black'"});
  if (s.tightened_state.rows() > 0) cs.push_back({"dX- (tightened)", project(s.tightened_state, a, b, lp, 8), "lw 2 dt 2 lc rgb 'gray40'"});
  if (s.rpi.rows() > 0) cs.push_back({"Z_x (tube)", project(s.rpi, a, b, lp), "lw 2 lc rgb 'red'"});
  for (const auto& n : d.nodes)
    if (n.terminal_set.rows() > 0)
      cs.push_back({"X_f(" + std::to_string(n.id) + ")", project(n.terminal_set, a, b, lp), "lw 1"});
  writePlot(dir, "sets_" + label(d, a) + "_" + label(d, b), label(d, a), label(d, b), cs);
}

void plotInputs(const core::DesignArtifact& d, const std::filesystem::path& dir, core::LpSolver& lp) {
  const auto& s = d.sets;
  if (d.nodes.empty() || d.nodes.front().K.rows() < 2 || s.input_limits.dim() < 2) return;
  std::vector<Curve> cs;
  for (const auto& n : d.nodes) {
    if (n.K.rows() < 2) continue;
    const VectorXd u0 = n.u_center.size() >= 2 ? n.u_center : VectorXd(s.input_limits.center());
    const MatrixXd M = -n.K.topRows(2);
    cs.push_back({"U - u_c (node " + std::to_string(n.id) + ")",
                  boxPolygon(s.input_limits.lower[0] - u0[0], s.input_limits.upper[0] - u0[0],
                             s.input_limits.lower[1] - u0[1], s.input_limits.upper[1] - u0[1]),
                  "lw 2 lc rgb 'black'"});
    if (s.rpi.rows() > 0) cs.push_back({"-K Z_x (node " + std::to_string(n.id) + ")", imageOf(s.rpi, M, lp), "lw 2"});
    if (n.terminal_set.rows() > 0)
      cs.push_back({"-K X_f (node " + std::to_string(n.id) + ")", imageOf(n.terminal_set, M, lp), "lw 1 dt 2"});
  }
  writePlot(dir, "sets_inputs", "d" + ulabel(d, 0), "d" + ulabel(d, 1), cs);
}

std::string widthLine(const HPolytope& S, const core::DesignArtifact& d, core::LpSolver& lp) {
  std::ostringstream o;
  o << std::setprecision(4);
  for (Index i = 0; i < S.dim(); ++i) {
    const VectorXd e = VectorXd::Unit(S.dim(), i);
    const core::LpResult up = lp.maximize(e, S.H, S.h), lo = lp.maximize(-e, S.H, S.h);
    o << (i ? " " : "") << label(d, i) << "=";
    if (up.optimal() && lo.optimal()) o << up.value + lo.value;
    else o << (up.status == core::LpStatus::kInfeasible ? "empty" : "unbounded");
  }
  return o.str();
}

}  // namespace

void registerSetsCommand(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("sets", "Show the tube sets of a design artifact and plot 2-D projections");
  auto design_file = std::make_shared<std::string>();
  auto plot_dir = std::make_shared<std::string>();
  cmd->add_option("DESIGN", *design_file, "design artifact (DESIGN.json)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--plot", *plot_dir, "directory for PNG projections (x-z, theta-v_f, inputs)");
  cmd->callback([&ctx, design_file, plot_dir] {
    const core::DesignArtifact d = core::readDesignArtifact(*design_file);
    design::GlpkLpSolver lp;
    const auto& s = d.sets;
    if (!s.computed) {
      std::cout << "no tube sets in " << *design_file << " (designed with --no-sets?)\n";
      ctx.exit_code = kExitInfeasible;
      return;
    }
    std::cout << "tube sets: " << (s.certified ? "proved" : "NOT proved") << ", " << s.seconds << " s";
    if (!s.message.empty()) std::cout << ": " << s.message;
    std::cout << "\ndesign certified: " << (d.certified() ? "true" : "false");
    if (!d.certified()) std::cout << " (weakest link: " << d.certification.weakest << ")";
    std::cout << "\n";
    const bool per_node = s.tube == "per_node" && s.rpi.rows() > 0;
    if (s.rpi.rows() > 0)
      std::cout << "  Z_x" << (per_node ? " (envelope of the per-node tubes)" : "") << ": " << s.rpi.rows() << " rows, widths "
                << widthLine(s.rpi, d, lp) << "\n";
    if (per_node)  // decision 131: Z_i = {H e ≤ c_i} and ΔX₋,i per node
      for (const auto& n : d.nodes) {
        std::cout << "  Z_" << n.id << ": widths " << widthLine(core::HPolytope(s.rpi.H, n.tube_offsets), d, lp) << "\n";
        if (n.tightened_state.rows() > 0)
          std::cout << "  dX-(" << n.id << "): widths " << widthLine(n.tightened_state, d, lp) << "\n";
      }
    if (s.tightened_state.rows() > 0)
      std::cout << "  dX-: " << s.tightened_state.rows() << " rows, widths " << widthLine(s.tightened_state, d, lp) << "\n";
    if (s.input_tightening.size() > 0) {
      std::cout << "  dU- margins [lower; upper]:";
      for (Index i = 0; i < s.input_tightening.size(); ++i) std::cout << " " << s.input_tightening[i];
      std::cout << "\n";
    }
    for (const auto& n : d.nodes)
      if (n.terminal_set.rows() > 0)
        std::cout << "  X_f(" << n.id << "): " << n.terminal_set.rows() << " rows, widths "
                  << widthLine(n.terminal_set, d, lp) << "\n";
    if (!plot_dir->empty()) {
      // Written atomically, one writer at a time, like mission --out (decisions 91, 114).
      core::OutputDirectory od(*plot_dir, "--plot");
      const std::filesystem::path dir(od.path());
      const Index n = s.rpi.rows() > 0 ? s.rpi.dim() : (d.nodes.empty() ? 0 : d.nodes.front().K.cols());
      if (n >= 2) plotStatePair(d, stateIndex(d, "x", 0), stateIndex(d, "z", 1), dir, lp);
      if (n >= 4) plotStatePair(d, stateIndex(d, "theta", 2), stateIndex(d, "v_f", 3), dir, lp);
      plotInputs(d, dir, lp);
      od.commit();
      std::cout << "plots written to " << od.target() << "\n";
    }
    ctx.exit_code = s.certified ? kExitOk : kExitInfeasible;
  });
}

}  // namespace tubewalk::apps
