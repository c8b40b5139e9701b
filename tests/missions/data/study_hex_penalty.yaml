type: horizon
mission: ../../../examples/missions/crazyflie_forward.yaml
horizons: [1, 2]
penalties: [lmi, 0x10L]
