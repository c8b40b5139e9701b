#pragma once
/// @file gnuplot.hpp
/// Runs a gnuplot script headless (pngcairo), capturing its output. Plots are a convenience:
/// a missing or failing gnuplot is reported, never fatal.
#include <string>

namespace tubewalk::missions {

/// Writes `script` to a temporary file and runs `gnuplot` on it. Returns false with the reason
/// (gnuplot's stderr or "gnuplot not found") in `why`.
bool runGnuplot(const std::string& script, std::string* why);

/// Writes `script` to DIR/NAME (kept: it reproduces the plot with `cd DIR && gnuplot NAME`) and runs
/// gnuplot on it in DIR, so that the script names its files relative to DIR.
bool runGnuplotIn(const std::string& dir, const std::string& name, const std::string& script, std::string* why);

/// Quotes a path for a gnuplot string literal.
[[nodiscard]] std::string gpQuote(const std::string& path);

}  // namespace tubewalk::missions
