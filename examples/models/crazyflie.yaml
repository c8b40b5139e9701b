# The CrazyFlie longitudinal model of core/crazyflie.hpp (paper model, no Coriolis terms) written
# as a YAML model (docs/model-format.md). tests/core/test_expression_model.cpp proves it equal to
# the compiled crazyflie_longitudinal: values, AutoDiff Jacobians, interval enclosures.
model:
  name: crazyflie_yaml
  description: CrazyFlie longitudinal model, states [x z theta v_f v_u iz], inputs [T omega]
  states:
    - {name: x, unit: m}
    - {name: z, unit: m}
    - {name: theta, unit: rad, angle: true}
    - {name: v_f, unit: m/s}
    - {name: v_u, unit: m/s}
    - {name: iz, unit: m*s}
  inputs:
    - {name: T, unit: N}
    - {name: omega, unit: rad/s}
  parameters:
    mass: {value: 0.034, unit: kg, description: vehicle mass}
    gravity: {value: 9.81, unit: m/s^2, description: gravitational acceleration}
  equations:
    x: v_f*cos(theta) + v_u*sin(theta)
    z: -v_f*sin(theta) + v_u*cos(theta)
    theta: omega
    v_f: gravity*sin(theta)
    v_u: T/mass - gravity*cos(theta)
    iz: z
  steady_state: {T: mass*gravity, omega: 0}
