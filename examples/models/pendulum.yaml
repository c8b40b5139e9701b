# The torque-driven pendulum of core/pendulum.hpp as a YAML model (docs/model-format.md);
# phi = 0 hangs down. No steady_state section: the steady-state torque m g l sin(phi) is found
# by Newton on the equations.
model:
  name: pendulum_yaml
  description: torque-driven pendulum, states [phi phi_dot], input [tau]
  states:
    - {name: phi, unit: rad, angle: true}
    - {name: phi_dot, unit: rad/s}
  inputs:
    - {name: tau, unit: N*m}
  parameters:
    mass: {value: 1.0, unit: kg}
    length: {value: 1.0, unit: m}
    damping: {value: 0.1, unit: N*m*s/rad}
    gravity: {value: 9.81, unit: m/s^2}
  equations:
    phi: phi_dot
    phi_dot: (tau - damping*phi_dot)/(mass*length^2) - gravity/length*sin(phi)
