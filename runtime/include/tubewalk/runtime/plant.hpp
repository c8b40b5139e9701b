#pragma once
/// @file plant.hpp
/// The simulated plant of the closed loop (SPEC §8): the continuous model integrated with
/// classical RK4 over `substeps` equal sub-steps of T_s (input held over the sample), input
/// saturation to the absolute limits U, and an additive per-sample disturbance d ∈ D
/// (docs/decisions.md 3: x⁺ = f(x, sat(u)) + d), sampled from a seeded generator:
///   kNone     d = 0
///   kUniform  d uniform in the box D
///   kVertex   d a uniformly chosen vertex of D (worst-case vertices)
/// The plant model is independent of the design model (e.g. Coriolis on while the design had it
/// off): see plantModel().
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/model.hpp"
#include "tubewalk/core/sets.hpp"

namespace tubewalk::runtime {

enum class DisturbanceMode { kNone, kUniform, kVertex };
[[nodiscard]] std::string toString(DisturbanceMode m);
/// "none" | "uniform" | "vertex"; throws InputError(field "disturbance") otherwise.
[[nodiscard]] DisturbanceMode parseDisturbanceMode(const std::string& s);

struct PlantOptions {
  int substeps = 10;                              ///< RK4 sub-steps per sample, ≥ 1
  DisturbanceMode disturbance = DisturbanceMode::kNone;
  core::Box disturbance_box;                      ///< D (n), needed unless kNone
  std::uint64_t seed = 1;                         ///< disturbance generator seed
  core::Box input_limits;                         ///< U (m), absolute; empty: no saturation
  /// Throws InputError naming the first violated rule for a plant with n states, m inputs.
  void validate(int n, int m) const;
};

/// The model named in the design artifact with its parameters, optionally overriding the
/// `coriolis` parameter (for a plant that differs from the design model). Throws InputError when
/// the model has no such parameter.
[[nodiscard]] std::shared_ptr<const core::ContinuousModel> plantModel(const core::DesignArtifact& design,
                                                                      std::optional<bool> coriolis = std::nullopt);

class Plant {
 public:
  Plant(std::shared_ptr<const core::ContinuousModel> model, double sample_time, PlantOptions options);

  [[nodiscard]] int stateDim() const { return map_.stateDim(); }
  [[nodiscard]] int inputDim() const { return map_.inputDim(); }
  [[nodiscard]] const PlantOptions& options() const { return options_; }

  /// sat(u) to the input limits (identity when no limits). @param u, @param u_sat size m
  void saturate(const VectorXd& u, VectorXd& u_sat) const;
  /// Draws the next disturbance (size n) from the seeded generator.
  void drawDisturbance(VectorXd& d);
  /// x⁺ = f_RK4(x, sat(u)) + d with d drawn from the generator; returns the applied d.
  /// @param x size n, @param u size m (unsaturated command), @param x_next out, size n
  void step(const VectorXd& x, const VectorXd& u, VectorXd& x_next, VectorXd* applied_input = nullptr,
            VectorXd* disturbance = nullptr);

 private:
  core::DiscreteModel map_;
  PlantOptions options_;
  std::mt19937_64 rng_;
};

}  // namespace tubewalk::runtime
