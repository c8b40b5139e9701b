#include "tubewalk/core/reference.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"

namespace tubewalk::core {
namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  for (auto& s : out) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }
  return out;
}

/// Largest magnitude of a reference value (positions, angles, speeds, inputs in SI units).
constexpr double kMaxReferenceMagnitude = 1e12;

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

void Reference::validate(const std::string& source) const {
  const std::size_t N = t.size();
  if (x.size() != N || u.size() != N || node.size() != N)
    throw InputError("", std::to_string(N) + " samples", "t, x, u and node must have equal lengths", source);
  for (std::size_t k = 0; k < N; ++k) {
    if (x[k].size() != static_cast<Index>(state_names.size()))
      throw InputError("x_ref", std::to_string(x[k].size()), "sample " + std::to_string(k) + " has the wrong state size",
                       source);
    if (u[k].size() != static_cast<Index>(input_names.size()))
      throw InputError("u_ref", std::to_string(u[k].size()), "sample " + std::to_string(k) + " has the wrong input size",
                       source);
    if (k > 0 && !(t[k] > t[k - 1]))
      throw InputError("t", fmt(t[k]), "sample " + std::to_string(k) + ": times must increase", source);
  }
}

std::string toCsv(const Reference& r) {
  std::ostringstream s;
  s << "t";
  for (const auto& n : r.state_names) s << ",x_ref_" << n;
  for (const auto& n : r.input_names) s << ",u_ref_" << n;
  s << ",node\n";
  for (int k = 0; k < r.size(); ++k) {
    s << fmt(r.t[static_cast<std::size_t>(k)]);
    for (Index i = 0; i < r.x[static_cast<std::size_t>(k)].size(); ++i) s << "," << fmt(r.x[static_cast<std::size_t>(k)][i]);
    for (Index i = 0; i < r.u[static_cast<std::size_t>(k)].size(); ++i) s << "," << fmt(r.u[static_cast<std::size_t>(k)][i]);
    s << "," << r.node[static_cast<std::size_t>(k)] << "\n";
  }
  return s.str();
}

Reference referenceFromCsv(const std::string& text, const std::string& source,
                           const std::vector<std::string>& state_names, const std::vector<std::string>& input_names) {
  requireUtf8(text, source);
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError("header", "(empty file)", "expected a header line t,x_ref_<state>...,u_ref_<input>...,node", source, 1);
  const auto header = splitCsv(line);
  Reference r;
  if (header.empty() || header[0] != "t") throw InputError("header", header.empty() ? "" : header[0], "first column must be t", source, 1);
  std::size_t c = 1;
  while (c < header.size() && header[c].rfind("x_ref_", 0) == 0) r.state_names.push_back(header[c++].substr(6));
  while (c < header.size() && header[c].rfind("u_ref_", 0) == 0) r.input_names.push_back(header[c++].substr(6));
  if (c != header.size() - 1 || header[c] != "node")
    throw InputError("header", line, "columns must be t, x_ref_<state>..., u_ref_<input>..., node", source, 1);
  if (!state_names.empty() && r.state_names != state_names) {
    std::string want;
    for (const auto& n : state_names) want += " x_ref_" + n;
    throw InputError("header", line, "state columns must be" + want, source, 1);
  }
  if (!input_names.empty() && r.input_names != input_names) {
    std::string want;
    for (const auto& n : input_names) want += " u_ref_" + n;
    throw InputError("header", line, "input columns must be" + want, source, 1);
  }
  const std::size_t n = r.state_names.size(), m = r.input_names.size();
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = splitCsv(line);
    if (cells.size() != header.size())
      throw InputError("row", std::to_string(cells.size()) + " columns", "expected " + std::to_string(header.size()), source, lineno);
    std::vector<double> v(cells.size());
    for (std::size_t i = 0; i + 1 < cells.size(); ++i) {
      if (auto rule = parseDecimal(cells[i], v[i])) throw InputError(header[i], cells[i], *rule, source, lineno);
      if (std::abs(v[i]) > kMaxReferenceMagnitude)
        throw InputError(header[i], cells[i], "must be within +-1e12", source, lineno);
    }
    {
      // node: a decimal integer in [0, 1e9] (no sign, fraction or exponent).
      const std::string& cell = cells.back();
      const bool digits = !cell.empty() && cell.size() <= 10 && cell.find_first_not_of("0123456789") == std::string::npos;
      if (!digits || std::stoll(cell) > 1000000000)
        throw InputError("node", cell, "must be a node id (integer in [0, 1000000000])", source, lineno);
      v.back() = static_cast<double>(std::stoll(cell));
    }
    r.t.push_back(v[0]);
    VectorXd x(static_cast<Index>(n)), u(static_cast<Index>(m));
    for (std::size_t i = 0; i < n; ++i) x[static_cast<Index>(i)] = v[1 + i];
    for (std::size_t i = 0; i < m; ++i) u[static_cast<Index>(i)] = v[1 + n + i];
    r.x.push_back(x);
    r.u.push_back(u);
    if (!r.t.empty() && r.t.size() > 1 && !(v[0] > r.t[r.t.size() - 2]))
      throw InputError("t", cells[0], "times must increase (previous sample: " + fmt(r.t[r.t.size() - 2]) + ")",
                       source, lineno);
    r.node.push_back(static_cast<int>(v.back()));
  }
  if (r.t.empty()) throw InputError("samples", "(none)", "a reference needs at least one sample row", source, lineno);
  r.validate(source);
  return r;
}

void writeReference(const Reference& r, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError("", path, "cannot be written", path);
  out << toCsv(r);
}

Reference readReference(const std::string& path, const std::vector<std::string>& state_names,
                        const std::vector<std::string>& input_names) {
  return referenceFromCsv(readInputFile(path, "reference"), path, state_names, input_names);
}

}  // namespace tubewalk::core
