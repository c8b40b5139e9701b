# A horizon study whose horizon list repeats an entry: `tubewalk study` refuses it, and so must
# `tubewalk check` (it used to read only `type` and `mission` of a horizon study and say ok).
type: horizon
mission: ../../../examples/missions/crazyflie_forward.yaml
horizons: [1, 2,
           2]
runs: 2
