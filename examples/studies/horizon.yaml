# Horizon study (issue 7): the tube MPC with the certified LMI terminal penalty P_i against the same
# MPC with P = L and P = 10 L, for N_H = 1 … 10, over Monte-Carlo flights of the forward mission.
# Run: build/bin/tubewalk study examples/studies/horizon.yaml --out out/horizon
# (needs certified tube sets; add --no-sets to compare the penalties with the untightened
# constraints, not certified, as stated in the table header; table in docs/results.md).
# Run r of every row uses initial-error seed `seed` + 7919 r and disturbance seed `seed` + r.
type: horizon
name: terminal penalty vs horizon, forward flight
mission: ../missions/crazyflie_forward.yaml
horizons: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
penalties: [lmi, L, 10L]
runs: 20
seed: 1
extra_samples: 50
# terminal: none      # uncomment to compare the penalties without the terminal set constraint
