// Plan plots through gnuplot (pngcairo), piped as a script file; no library dependency.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "tubewalk/planning/planner.hpp"

#ifndef TUBEWALK_GNUPLOT
#define TUBEWALK_GNUPLOT "gnuplot"
#endif

namespace tubewalk::planning {

bool writePlanPlot(const Mission& m, const core::Reference& r, const std::string& png_path, std::string* why) {
  auto failWith = [why](const std::string& s) {
    if (why != nullptr) *why = s;
    return false;
  };
  if (r.size() == 0) return failWith("empty reference");
  const std::string gnuplot = TUBEWALK_GNUPLOT;
  if (gnuplot.empty() || gnuplot.find("NOTFOUND") != std::string::npos) return failWith("gnuplot not found at build time");
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tubewalk_plot_" + std::to_string(std::hash<std::string>{}(png_path)));
  fs::create_directories(dir);
  const fs::path data = dir / "ref.dat", script = dir / "plot.gp";
  {
    std::ofstream d(data);
    d.precision(10);
    for (int k = 0; k < r.size(); ++k) {
      const auto ku = static_cast<std::size_t>(k);
      d << r.t[ku];
      for (Index i = 0; i < r.x[ku].size(); ++i) d << " " << r.x[ku][i];
      for (Index i = 0; i < r.u[ku].size(); ++i) d << " " << r.u[ku][i];
      d << " " << r.node[ku] << "\n";
    }
  }
  const auto& states = m.problem.model->states();
  const auto& inputs = m.problem.model->inputs();
  const int n = static_cast<int>(states.size());
  auto col = [](int i) { return std::to_string(i + 2); };  // state i is column i + 2
  std::ostringstream s;
  s << "set terminal pngcairo size 1400,1000 noenhanced\n"
    << "set output '" << png_path << "'\n"
    << "set multiplot layout 2,2 title 'mission " << m.name << " (" << r.size() << " samples)'\n"
    << "set grid\n";
  // x–z path with obstacles (and their margin).
  s << "set title 'path in the x-z plane'\nset xlabel 'x [m]'\nset ylabel 'z [m]'\nset size ratio -1\n";
  int obj = 1;
  for (const auto& o : m.obstacles) {
    if (o.shape == Obstacle::Shape::kCircle) {
      s << "set object " << obj++ << " circle at " << o.cx << "," << o.cz << " size " << o.radius
        << " fc rgb 'gray40' fs solid 0.6 noborder\n";
      if (m.obstacle_margin > 0)
        s << "set object " << obj++ << " circle at " << o.cx << "," << o.cz << " size " << o.radius + m.obstacle_margin
          << " fs empty border rgb 'gray40' dt 2\n";
    } else {
      s << "set object " << obj++ << " rect from " << o.cx - o.hx << "," << o.cz - o.hz << " to " << o.cx + o.hx << ","
        << o.cz + o.hz << " fc rgb 'gray40' fs solid 0.6 noborder\n";
      if (m.obstacle_margin > 0)
        s << "set object " << obj++ << " rect from " << o.cx - o.hx - m.obstacle_margin << ","
          << o.cz - o.hz - m.obstacle_margin << " to " << o.cx + o.hx + m.obstacle_margin << ","
          << o.cz + o.hz + m.obstacle_margin << " fs empty border rgb 'gray40' dt 2\n";
    }
  }
  s << "plot '" << data.string() << "' u " << col(m.position_x) << ":" << col(m.position_z)
    << " w l lw 2 t 'reference', '' u " << col(m.position_x) << ":" << col(m.position_z)
    << " every ::0::0 w p pt 7 ps 1.5 t 'start', '' u " << col(m.position_x) << ":" << col(m.position_z)
    << " every ::" << r.size() - 1 << " w p pt 5 ps 1.5 t 'goal'\n";
  s << "unset object\nset size noratio\nset xlabel 't [s]'\n";
  // Angles (scheduling coordinates) with the node on the second axis.
  s << "set title 'angles and node'\nset ylabel 'rad'\nset y2label 'node'\nset y2tics\nplot ";
  bool first = true;
  for (int i = 0; i < n; ++i) {
    if (!states[static_cast<std::size_t>(i)].angle) continue;
    s << (first ? "" : ", ") << "'" << data.string() << "' u 1:" << col(i) << " w l lw 2 t '" << states[static_cast<std::size_t>(i)].name << "'";
    first = false;
  }
  s << (first ? "" : ", ") << "'" << data.string() << "' u 1:" << n + inputs.size() + 2 << " axes x1y2 w steps t 'node'\n";
  s << "unset y2tics\nunset y2label\n";
  // Inputs, each on its own axis.
  s << "set title 'inputs'\nset ylabel '" << inputs[0].name << " [" << inputs[0].unit << "]'\n";
  if (inputs.size() > 1) s << "set y2tics\nset y2label '" << inputs[1].name << " [" << inputs[1].unit << "]'\n";
  s << "plot '" << data.string() << "' u 1:" << n + 2 << " w steps lw 2 t '" << inputs[0].name << "'";
  if (inputs.size() > 1) s << ", '' u 1:" << n + 3 << " axes x1y2 w steps lw 2 t '" << inputs[1].name << "'";
  s << "\nunset y2tics\nunset y2label\n";
  // The other states (velocities, ...).
  s << "set title 'other states'\nset ylabel ''\nplot ";
  first = true;
  for (int i = 0; i < n; ++i) {
    if (i == m.position_x || i == m.position_z || states[static_cast<std::size_t>(i)].angle) continue;
    s << (first ? "" : ", ") << "'" << data.string() << "' u 1:" << col(i) << " w l lw 2 t '" << states[static_cast<std::size_t>(i)].name
      << " [" << states[static_cast<std::size_t>(i)].unit << "]'";
    first = false;
  }
  if (first) s << "0 t ''";
  s << "\nunset multiplot\n";
  {
    std::ofstream g(script);
    g << s.str();
  }
  const std::string cmd = "'" + gnuplot + "' '" + script.string() + "' 2>'" + (dir / "gnuplot.err").string() + "'";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  const bool ok = rc == 0 && fs::exists(png_path) && fs::file_size(png_path, ec) > 0;
  if (!ok) {
    std::ifstream e(dir / "gnuplot.err");
    std::ostringstream es;
    es << e.rdbuf();
    return failWith("gnuplot failed (exit " + std::to_string(rc) + "): " + es.str());
  }
  fs::remove_all(dir, ec);
  return true;
}

}  // namespace tubewalk::planning
