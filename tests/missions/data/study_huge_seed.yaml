type: horizon
mission: ../../../examples/missions/crazyflie_forward.yaml
horizons: [1, 2]
seed: 9223372036854775808
