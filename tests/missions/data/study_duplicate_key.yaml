type: horizon
mission: ../../../examples/missions/crazyflie_forward.yaml
horizons: [1, 2]
runs: 2
runs: 3
