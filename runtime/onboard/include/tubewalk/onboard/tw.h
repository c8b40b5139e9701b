#ifndef TUBEWALK_ONBOARD_TW_H
#define TUBEWALK_ONBOARD_TW_H
/**
 * @file tw.h
 * Freestanding tube-MPC step behind a C ABI (docs/onboard.md, docs/decisions.md 86).
 *
 * The same step as tubewalk::runtime::TubeMpc (SPEC §6) in single precision with every size fixed
 * at compile time by the exported design (`tubewalk export`, docs/export-format.md): scheduler
 * along the exported walk (held at its last sample beyond the end), the LTV model A_k, B_k of the
 * design map along the reference, the project's structured interior-point QP in float with the
 * active-set polish, law (11) u = sat_U(u_ref + ū*_0 − K_σ(k)(Δx − x̄*_0)) and the fallback
 * u_ref − K Δx clamped to U ∩ (u_ref ⊕ ΔU). No heap, no exceptions, no RTTI, no stdio.
 *
 * The translation unit that implements it includes "tw_design.h" from the export directory;
 * TW_NX, TW_NU, ... come from there.
 */
#include <stdint.h>

#include "tw_design.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What tw_step applied (same meaning as tubewalk::runtime::StepStatus, plus kNotInitialised). */
typedef enum tw_status {
  TW_OPTIMAL = 0,              /**< QP solved to tolerance, law (11) */
  TW_SUBOPTIMAL = 1,           /**< QP iteration budget hit, last iterate usable, law (11) */
  TW_FALLBACK = 2,             /**< QP not usable: auxiliary law u_ref − K Δx, clamped */
  TW_INVALID_MEASUREMENT = 3,  /**< NaN/Inf in x_meas: sat_U(u_ref(k)) applied, warm start dropped */
  TW_NOT_INITIALISED = 4       /**< tw_init has not succeeded: u = sat_U(u_ref(k)) (or 0 without a reference) */
} tw_status;

/** Result codes of tw_init. */
typedef enum tw_init_result {
  TW_INIT_OK = 0,
  TW_INIT_NO_REFERENCE = -1,   /**< the export has no reference (export with --reference) */
  TW_INIT_BAD_WALK = -2,       /**< a consecutive pair of the walk is not an edge (successor list) */
  TW_INIT_BAD_TABLES = -3      /**< a table entry is out of range (node index, row counts) */
} tw_init_result;

/** Details of the last tw_step (plain data). */
typedef struct tw_info {
  uint8_t qp_status;            /**< tubewalk::runtime::SolveStatus of the QP (0 solved, 1 max_iterations, 2 infeasible, 3 numerical_failure, 4 invalid_input) */
  uint8_t saturated;            /**< the command left U and was saturated */
  uint8_t input_error_clamped;  /**< fallback only: the auxiliary law left u_ref ⊕ ΔU */
  uint8_t off_cell;             /**< the measured scheduling coordinate is outside the cell of σ(k) */
  int16_t iterations;           /**< QP iterations */
  int16_t node_id;              /**< design node id σ(k) */
  float objective;              /**< QP objective (valid when usable) */
  float xbar0[TW_NX];           /**< x̄*_0 (usable steps; zero otherwise) */
  float ubar0[TW_NU];           /**< ū*_0 (usable steps; zero otherwise) */
} tw_info;

/** Validates the exported tables (walk against the successor lists, row counts) and sets up the
 *  solver. Call once before tw_step; returns TW_INIT_OK or a negative tw_init_result. */
int tw_init(void);

/** One control step at sample k (k = 0 at the first reference sample; 25 Hz for the drone).
 *  @param x_meas measured state, TW_NX entries in the design's units (TW_STATE_NAMES)
 *  @param k      sample index; the walk and the reference are held at their last sample beyond the end
 *  @param u      out: input to apply, TW_NU entries (TW_INPUT_NAMES units)
 *  Never allocates, never blocks; the returned status says whether the QP was used. */
tw_status tw_step(const float x_meas[TW_NX], uint32_t k, float u[TW_NU]);

/** Details of the last tw_step. */
const tw_info* tw_last_info(void);

/** Forgets the previous solution: the next step starts the QP cold. */
void tw_reset(void);

#ifdef __cplusplus
}
#endif
#endif
