#pragma once
/// @file reference_track.hpp
/// Hand-over of a reference between a planner thread and the control loop (issue 18,
/// docs/decisions.md 96, 97).
///
/// `ReferenceTrack` is plain data: the samples a walk scheduler reads (x_ref, u_ref, σ, the index of
/// σ in the design's node list, the Jacobians A, B of the design's map at every sample), in buffers
/// of a fixed capacity sized at setup. Filling one (`fillTrack`) linearises the design's map at
/// every sample: it runs on the planner's thread, never in the loop.
///
/// `ReferenceExchange` hands a filled track to the loop without a lock and without allocation: two
/// tracks (the one the loop flies and a spare) and one atomic state word (a double buffer with a
/// hand-shake):
/// ```
///   planner                                  loop (once per sample, wait-free)
///   t = writable()   (state idle|answered)   o = pending()  (state offered → the spare)
///   fill t; offer()  → offered               adopt(k): active := spare → adopted
///                                            refuse(k, why)            → refused
///   answer()  (adopted|refused, sample k) → idle
/// ```
/// The planner writes only the spare while the state is idle/answered; the loop reads the spare only
/// while it is offered and switches `active` before it answers, so the planner's next spare is the
/// track the loop no longer flies. Every transition is one atomic store (release) seen by one load
/// (acquire). One producer thread and one consumer thread.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

struct ReferenceTrack {
  int n = 0, m = 0;
  int length = 0;                  ///< samples in use (≤ capacity())
  double t0 = 0.0;                 ///< time of sample 0 (s)
  double sample_time = 0.0;        ///< T_s (s)
  std::vector<VectorXd> x, u;      ///< capacity() entries of size n, m
  std::vector<MatrixXd> A, B;      ///< capacity() Jacobians (n×n, n×m) of the design's map at (x, u)
  std::vector<int> node;           ///< σ(k), node ids
  std::vector<int> node_index;     ///< index of σ(k) in the design's node list
  long splice_sample = 0;          ///< k_s: samples before it equal those of the track it replaces
  std::uint64_t sequence = 0;      ///< set by the producer (0: the initial reference)

  /// Sizes every buffer (allocates); length = 0.
  void allocate(int states, int inputs, int capacity);
  [[nodiscard]] int capacity() const noexcept { return static_cast<int>(x.size()); }
};

/// The design's discrete map (model, parameters, discretisation of the artifact), built once.
class DesignMap {
 public:
  explicit DesignMap(const DesignArtifact& design);
  [[nodiscard]] int stateDim() const noexcept { return map_.stateDim(); }
  [[nodiscard]] int inputDim() const noexcept { return map_.inputDim(); }
  [[nodiscard]] const DiscreteModel& map() const noexcept { return map_; }
  /// The model's affine Jacobian parametrisation when a node of the design has a plant-map
  /// correction (decision 106), else null.
  [[nodiscard]] const AffineJacobianParametrization* parametrization() const noexcept {
    return par_ ? &*par_ : nullptr;
  }

 private:
  DiscreteModel map_;
  std::optional<AffineJacobianParametrization> par_;
};

/// Fills `out` (allocated with the design's n, m and a capacity ≥ r.size()) from `r`: samples,
/// node indices and the Jacobians of the design's discrete map. Returns "" on success, else the
/// reason (capacity, sizes, a node the design does not have, non-finite data); `out` is then
/// unusable (length 0). Runs on the planner's thread (the AutoDiff Jacobians may allocate).
[[nodiscard]] std::string fillTrack(const DesignMap& map, const DesignArtifact& design, const Reference& r,
                                    ReferenceTrack& out);

/// Why the loop refused an offered track.
enum class Refusal : std::uint8_t {
  kNone,
  kSplicePassed,   ///< k_s < the sample the loop is at: the plan came too late
  kMismatch,       ///< sizes, sample time or t0 differ from the flown track
  kDiscontinuous,  ///< x_ref or u_ref differ from the flown track before k_s (no continuation)
  kWalk,           ///< unknown node, or a consecutive pair that is not an edge of the design graph
  kSchedule,       ///< the loop flies a stage-weight schedule (precomputed per sample): no adoption
};
[[nodiscard]] const char* toString(Refusal r) noexcept;

class ReferenceExchange {
 public:
  enum class State : std::uint8_t { kIdle, kOffered, kAdopted, kRefused };
  struct Answer {
    State state = State::kIdle;    ///< kAdopted or kRefused when answered
    std::uint64_t sequence = 0;    ///< of the answered track
    long sample = -1;              ///< loop sample at which it was answered
    Refusal refusal = Refusal::kNone;
  };

  /// Allocates both tracks (n, m, capacity). No track is active: the loop flies its own.
  ReferenceExchange(int states, int inputs, int capacity);
  ReferenceExchange(const ReferenceExchange&) = delete;
  ReferenceExchange& operator=(const ReferenceExchange&) = delete;

  // Planner side (one thread).
  /// The spare track to fill, nullptr while an offer waits for its answer.
  [[nodiscard]] ReferenceTrack* writable() noexcept;
  /// Offers the spare (filled through writable()) to the loop.
  void offer() noexcept;
  /// The answer to the last offer once given (state kAdopted/kRefused; then idle again), else
  /// state kIdle (nothing offered) or kOffered (not answered yet).
  [[nodiscard]] Answer answer() noexcept;

  // Loop side (one thread, wait-free, no allocation).
  /// The offered track, nullptr when none.
  [[nodiscard]] const ReferenceTrack* pending() const noexcept;
  /// Adopts the offered track at loop sample k: it becomes active() (the spare is the old one).
  void adopt(long k) noexcept;
  void refuse(long k, Refusal why) noexcept;
  /// The track the loop flies since its last adoption (nullptr: none adopted yet).
  [[nodiscard]] const ReferenceTrack* active() const noexcept;

  /// The loop's clock: the sample it is at (written by the loop, read by the planner).
  void publishSample(long k) noexcept { sample_.store(k, std::memory_order_release); }
  [[nodiscard]] long loopSample() const noexcept { return sample_.load(std::memory_order_acquire); }
  /// Set by the loop when it ends (the planner stops waiting).
  void close() noexcept { closed_.store(true, std::memory_order_release); }
  [[nodiscard]] bool closed() const noexcept { return closed_.load(std::memory_order_acquire); }

 private:
  [[nodiscard]] int spare() const noexcept;
  ReferenceTrack tracks_[2];
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free && std::atomic<long>::is_always_lock_free);
  std::atomic<State> state_{State::kIdle};
  std::atomic<int> active_{-1};
  std::atomic<long> sample_{0};
  std::atomic<bool> closed_{false};
  // Written by the loop before it publishes its answer (release), read after (acquire).
  std::uint64_t answer_sequence_ = 0;
  long answer_sample_ = -1;
  Refusal answer_refusal_ = Refusal::kNone;
};

}  // namespace tubewalk::core
