type: horizon
mission: no_such_mission.yaml
horizons: [1, 2]
