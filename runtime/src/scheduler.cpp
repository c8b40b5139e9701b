#include "tubewalk/runtime/scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"

namespace tubewalk::runtime {
namespace {

std::string sizeText(const MatrixXd& M) { return std::to_string(M.rows()) + "x" + std::to_string(M.cols()); }

void demandSize(const MatrixXd& M, Index rows, Index cols, const std::string& field, const std::string& source) {
  if (M.rows() != rows || M.cols() != cols)
    throw InputError(field, sizeText(M), "must be " + std::to_string(rows) + "x" + std::to_string(cols), source);
  if (!M.allFinite()) throw InputError(field, "non-finite entry", "must be finite", source);
}

}  // namespace

WalkError checkWalk(const core::DesignArtifact& design, const std::vector<int>& walk) {
  WalkError e;
  for (std::size_t k = 0; k < walk.size(); ++k) {
    const core::NodeDesign* node = design.node(walk[k]);
    if (node == nullptr) {
      e.valid = false;
      e.sample = static_cast<int>(k);
      e.pair = {k > 0 ? walk[k - 1] : -1, walk[k]};
      e.message = "sample " + std::to_string(k) + ": node " + std::to_string(walk[k]) + " is not a node of the design";
      return e;
    }
    if (k == 0) continue;
    const core::NodeDesign* prev = design.node(walk[k - 1]);
    if (std::find(prev->successors.begin(), prev->successors.end(), walk[k]) == prev->successors.end()) {
      e.valid = false;
      e.sample = static_cast<int>(k);
      e.pair = {walk[k - 1], walk[k]};
      e.message = "sample " + std::to_string(k) + ": edge " + std::to_string(walk[k - 1]) + " -> " +
                  std::to_string(walk[k]) + " is not in the design graph";
      return e;
    }
  }
  return e;
}

Scheduler::Scheduler(const core::DesignArtifact& design, const core::Reference& reference, const std::string& source)
    : design_(design), reference_(reference) {
  const std::string design_src = design_.problem_file.empty() ? "design" : "design of " + design_.problem_file;
  if (design_.nodes.empty()) throw InputError("nodes", "[]", "the design has no nodes", design_src);
  if (design_.mpc.horizon < 1)
    throw InputError("mpc.horizon", std::to_string(design_.mpc.horizon), "must be >= 1", design_src);
  horizon_ = design_.mpc.horizon;
  sample_time_ = design_.sample_time;

  std::map<std::string, double> params(design_.model_parameters.begin(), design_.model_parameters.end());
  std::shared_ptr<const core::ContinuousModel> model = core::makeModel(design_.model, params);
  core::Discretization disc;
  disc.method = core::parseDiscretizationMethod(design_.discretization);
  disc.substeps = design_.substeps;
  disc.sample_time = design_.sample_time;
  const core::DiscreteModel map(model, disc);
  n_ = map.stateDim();
  m_ = map.inputDim();

  // Names: the reference must be in the model's coordinate order.
  const auto check_names = [&](const std::vector<std::string>& ref, const std::vector<std::string>& des,
                               const std::vector<std::string>& mod, const char* what) {
    const std::vector<std::string>& expected = des.empty() ? mod : des;
    if (ref.empty()) return;
    if (ref != expected) {
      std::string e, r;
      for (const auto& s : expected) e += (e.empty() ? "" : " ") + s;
      for (const auto& s : ref) r += (r.empty() ? "" : " ") + s;
      throw InputError(what, r, std::string("must match the design's names: ") + e, source);
    }
  };
  check_names(reference_.state_names, design_.state_names, model->stateNames(), "state names");
  check_names(reference_.input_names, design_.input_names, model->inputNames(), "input names");
  if (reference_.size() < 1) throw InputError("samples", "0", "the reference needs at least one sample", source);
  reference_.validate(source);
  for (std::size_t k = 0; k < reference_.x.size(); ++k) {
    if (reference_.x[k].size() != n_ || reference_.u[k].size() != m_)
      throw InputError("sample " + std::to_string(k), std::to_string(reference_.x[k].size()) + "+" +
                           std::to_string(reference_.u[k].size()),
                       "must have " + std::to_string(n_) + " states and " + std::to_string(m_) + " inputs", source);
    if (!reference_.x[k].allFinite() || !reference_.u[k].allFinite())
      throw InputError("sample " + std::to_string(k), "non-finite", "x_ref and u_ref must be finite", source);
    const double expected_t = reference_.t[0] + static_cast<double>(k) * sample_time_;
    if (std::abs(reference_.t[k] - expected_t) > 1e-6 * sample_time_ + 1e-9)
      throw InputError("t", std::to_string(reference_.t[k]),
                       "sample " + std::to_string(k) + ": samples must be spaced by the design sample time " +
                           std::to_string(sample_time_) + " s",
                       source);
  }

  // Design matrices.
  for (std::size_t i = 0; i < design_.nodes.size(); ++i) {
    const core::NodeDesign& nd = design_.nodes[i];
    const std::string f = "nodes[" + std::to_string(i) + "].";
    demandSize(nd.K, m_, n_, f + "K", design_src);
    demandSize(nd.P, n_, n_, f + "P", design_src);
    demandSize(nd.L, n_, n_, f + "L", design_src);
    demandSize(nd.R, m_, m_, f + "R", design_src);
    if (nd.terminal_set.rows() > 0 && nd.terminal_set.dim() != n_)
      throw InputError(f + "terminal_set.H", sizeText(nd.terminal_set.H), "must have " + std::to_string(n_) + " columns",
                       design_src);
    if (nd.input_tightening.size() != 0 && nd.input_tightening.size() != 2 * m_)
      throw InputError(f + "input_tightening", std::to_string(nd.input_tightening.size()) + " entries",
                       "must have 2m = " + std::to_string(2 * m_) + " entries", design_src);
  }

  // Walk.
  const WalkError we = checkWalk(design_, reference_.node);
  if (!we.valid)
    throw InputError("node", std::to_string(we.pair.first) + " -> " + std::to_string(we.pair.second), we.message,
                     source);
  walk_index_.resize(reference_.node.size());
  for (std::size_t k = 0; k < reference_.node.size(); ++k) {
    const core::NodeDesign* nd = design_.node(reference_.node[k]);
    walk_index_[k] = static_cast<std::size_t>(nd - design_.nodes.data());
  }

  // Prediction Jacobians at the reference points: the same map as the design.
  A_.resize(reference_.x.size());
  B_.resize(reference_.x.size());
  for (std::size_t k = 0; k < reference_.x.size(); ++k) map.jacobians(reference_.x[k], reference_.u[k], A_[k], B_[k]);

  angle_states_ = design_.angle_states;
  if (angle_states_.size() != static_cast<std::size_t>(n_)) angle_states_ = model->angleMask();
}

int Scheduler::sample(long k) const noexcept {
  const long last = static_cast<long>(walk_index_.size()) - 1;
  return static_cast<int>(std::clamp(k, 0L, last));
}

double Scheduler::time(long k) const noexcept {
  return reference_.t[0] + static_cast<double>(k) * sample_time_;
}

}  // namespace tubewalk::runtime
