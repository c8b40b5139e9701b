type: horizon
mission: ../../../examples/missions/crazyflie_forward.yaml
horizons: [1, 2]
threads: 100000
