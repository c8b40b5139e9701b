#include "tubewalk/core/reference_track.hpp"

#include <cmath>
#include <map>
#include <memory>

#include "tubewalk/core/expression_model.hpp"
#include "tubewalk/core/jacobian_correction.hpp"
#include "tubewalk/core/model_registry.hpp"

namespace tubewalk::core {
namespace {

DiscreteModel buildMap(const DesignArtifact& d) {
  std::map<std::string, double> params(d.model_parameters.begin(), d.model_parameters.end());
  if (d.model_definition) registerModelDefinition(*d.model_definition);
  std::shared_ptr<const ContinuousModel> model = makeModel(d.model, params);
  Discretization disc;
  disc.method = parseDiscretizationMethod(d.discretization);
  disc.substeps = d.substeps;
  disc.sample_time = d.sample_time;
  return DiscreteModel(model, disc);
}

}  // namespace

void ReferenceTrack::allocate(int states, int inputs, int capacity) {
  n = states;
  m = inputs;
  length = 0;
  const auto c = static_cast<std::size_t>(std::max(capacity, 0));
  x.assign(c, VectorXd::Zero(n));
  u.assign(c, VectorXd::Zero(m));
  A.assign(c, MatrixXd::Zero(n, n));
  B.assign(c, MatrixXd::Zero(n, m));
  node.assign(c, -1);
  node_index.assign(c, -1);
}

DesignMap::DesignMap(const DesignArtifact& design) : map_(buildMap(design)) {
  for (const NodeDesign& nd : design.nodes)
    if (nd.jacobian_correction.size() > 0) {
      par_ = map_.continuous().affineJacobian();
      break;
    }
}

std::string fillTrack(const DesignMap& map, const DesignArtifact& design, const Reference& r, ReferenceTrack& out) {
  out.length = 0;
  if (out.n != map.stateDim() || out.m != map.inputDim()) return "the track is sized for another model";
  if (r.size() < 1) return "the reference has no sample";
  if (r.size() > out.capacity())
    return "the reference has " + std::to_string(r.size()) + " samples, more than the capacity " +
           std::to_string(out.capacity()) + " sized at setup";
  if (r.x.size() != r.t.size() || r.u.size() != r.t.size() || r.node.size() != r.t.size())
    return "the reference's columns have different lengths";
  for (int k = 0; k < r.size(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (r.x[ku].size() != out.n || r.u[ku].size() != out.m) return "sample " + std::to_string(k) + " has wrong sizes";
    if (!r.x[ku].allFinite() || !r.u[ku].allFinite()) return "sample " + std::to_string(k) + " is not finite";
    const NodeDesign* nd = design.node(r.node[ku]);
    if (nd == nullptr) return "sample " + std::to_string(k) + ": node " + std::to_string(r.node[ku]) + " is not a design node";
    out.x[ku] = r.x[ku];
    out.u[ku] = r.u[ku];
    out.node[ku] = r.node[ku];
    out.node_index[ku] = static_cast<int>(nd - design.nodes.data());
    map.map().jacobians(r.x[ku], r.u[ku], out.A[ku], out.B[ku]);
    if (nd->jacobian_correction.size() > 0) {  // the node's plant-map correction (decision 106)
      const AffineJacobianParametrization* par = map.parametrization();
      if (par == nullptr || nd->jacobian_correction.rows() != (1 + par->count() + out.m) * out.n ||
          nd->jacobian_correction.cols() != out.n + out.m)
        return "node " + std::to_string(nd->id) + ": its jacobian_correction does not fit the model";
      applyJacobianCorrection(*par, nd->jacobian_correction, r.x[ku], r.u[ku], out.A[ku], out.B[ku]);
    }
  }
  out.t0 = r.t.front();
  out.sample_time = design.sample_time;
  out.length = r.size();
  return "";
}

const char* toString(Refusal r) noexcept {
  switch (r) {
    case Refusal::kNone:
      return "none";
    case Refusal::kSplicePassed:
      return "splice_passed";
    case Refusal::kMismatch:
      return "mismatch";
    case Refusal::kDiscontinuous:
      return "discontinuous";
    case Refusal::kWalk:
      return "walk";
    case Refusal::kSchedule:
      return "weight_schedule";
  }
  return "none";
}

ReferenceExchange::ReferenceExchange(int states, int inputs, int capacity) {
  tracks_[0].allocate(states, inputs, capacity);
  tracks_[1].allocate(states, inputs, capacity);
}

int ReferenceExchange::spare() const noexcept { return active_.load(std::memory_order_acquire) == 0 ? 1 : 0; }

ReferenceTrack* ReferenceExchange::writable() noexcept {
  const State s = state_.load(std::memory_order_acquire);
  if (s == State::kOffered) return nullptr;
  return &tracks_[spare()];
}

void ReferenceExchange::offer() noexcept { state_.store(State::kOffered, std::memory_order_release); }

ReferenceExchange::Answer ReferenceExchange::answer() noexcept {
  Answer a;
  a.state = state_.load(std::memory_order_acquire);
  if (a.state == State::kAdopted || a.state == State::kRefused) {
    a.sequence = answer_sequence_;
    a.sample = answer_sample_;
    a.refusal = answer_refusal_;
    state_.store(State::kIdle, std::memory_order_release);
  }
  return a;
}

const ReferenceTrack* ReferenceExchange::pending() const noexcept {
  if (state_.load(std::memory_order_acquire) != State::kOffered) return nullptr;
  return &tracks_[spare()];
}

void ReferenceExchange::adopt(long k) noexcept {
  const int s = spare();
  answer_sequence_ = tracks_[s].sequence;
  answer_sample_ = k;
  answer_refusal_ = Refusal::kNone;
  active_.store(s, std::memory_order_release);
  state_.store(State::kAdopted, std::memory_order_release);
}

void ReferenceExchange::refuse(long k, Refusal why) noexcept {
  answer_sequence_ = tracks_[spare()].sequence;
  answer_sample_ = k;
  answer_refusal_ = why;
  state_.store(State::kRefused, std::memory_order_release);
}

const ReferenceTrack* ReferenceExchange::active() const noexcept {
  const int a = active_.load(std::memory_order_acquire);
  return a < 0 ? nullptr : &tracks_[a];
}

}  // namespace tubewalk::core
