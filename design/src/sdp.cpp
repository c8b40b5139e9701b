#include "tubewalk/design/sdp.hpp"

#include <utility>

#include "tubewalk/core/error.hpp"

namespace tubewalk::design {

int SdpProblem::addBlock(int size) {
  if (size < 1) throw std::invalid_argument("SdpProblem::addBlock: size must be >= 1");
  block_sizes.push_back(size);
  return static_cast<int>(block_sizes.size()) - 1;
}

int SdpProblem::addVariable(double cost) {
  coefficient.emplace_back();
  c.conservativeResize(static_cast<Index>(coefficient.size()));
  c[c.size() - 1] = cost;
  return static_cast<int>(coefficient.size()) - 1;
}

namespace {
SdpEntry makeEntry(const std::vector<int>& sizes, int block, int r, int c, double v) {
  if (block < 0 || block >= static_cast<int>(sizes.size())) throw std::out_of_range("SdpProblem: block index");
  const int s = sizes[static_cast<std::size_t>(block)];
  if (r < 0 || c < 0 || r >= s || c >= s) throw std::out_of_range("SdpProblem: entry outside its block");
  if (r > c) std::swap(r, c);
  return {block, r, c, v};
}
}  // namespace

void SdpProblem::addConstant(int block, int r, int col, double v) {
  if (v != 0.0) constant.push_back(makeEntry(block_sizes, block, r, col, v));
}

void SdpProblem::addCoefficient(int var, int block, int r, int col, double v) {
  if (var < 0 || var >= variableCount()) throw std::out_of_range("SdpProblem: variable index");
  if (v != 0.0) coefficient[static_cast<std::size_t>(var)].push_back(makeEntry(block_sizes, block, r, col, v));
}

long long SdpProblem::matrixDimension() const {
  long long n = 0;
  for (int s : block_sizes) n += s;
  return n;
}

MatrixXd SdpProblem::evaluateBlock(int b, const VectorXd& y) const {
  const int s = block_sizes.at(static_cast<std::size_t>(b));
  MatrixXd M = MatrixXd::Zero(s, s);
  auto add = [&M](const SdpEntry& e, double scale) {
    M(e.row, e.col) += scale * e.value;
    if (e.row != e.col) M(e.col, e.row) += scale * e.value;
  };
  for (const auto& e : constant)
    if (e.block == b) add(e, 1.0);
  for (int i = 0; i < variableCount(); ++i)
    for (const auto& e : coefficient[static_cast<std::size_t>(i)])
      if (e.block == b) add(e, y[i]);
  return M;
}

std::string toString(SdpStatus s) {
  switch (s) {
    case SdpStatus::kOptimal: return "optimal";
    case SdpStatus::kInaccurate: return "inaccurate";
    case SdpStatus::kInfeasible: return "infeasible";
    case SdpStatus::kUnbounded: return "unbounded";
    case SdpStatus::kFailed: return "failed";
    case SdpStatus::kInvalid: return "invalid";
  }
  return "unknown";
}

void SdpOptions::validate() const {
  if (max_iterations < 1) throw InputError("design.max_iterations", std::to_string(max_iterations), "must be >= 1");
  if (!(tolerance > 0.0 && tolerance <= 1e-2))
    throw InputError("design.sdp_tolerance", std::to_string(tolerance), "must be in (0, 1e-2]");
}

}  // namespace tubewalk::design
