# A kinematic unicycle with a lateral (side-slip) speed input: position (x, y), heading psi on S^1,
# inputs forward speed v, lateral speed w and turn rate omega (a mecanum / omni-wheel base).
# The Jacobian depends on the heading through the rotation (cos psi, sin psi), the symmetry of
# the drone's pitch. The lateral input is what makes a node at rest certifiable: the pure
# unicycle (w = 0) cannot be stabilised at rest by any continuous feedback (Brockett), so no node
# whose region contains v = 0 would pass the LMI (docs/decisions.md 70).
model:
  name: slip_unicycle
  description: kinematic unicycle with side-slip speed, states [x y psi], inputs [v w omega]
  states:
    - {name: x, unit: m}
    - {name: y, unit: m}
    - {name: psi, unit: rad, angle: true}
  inputs:
    - {name: v, unit: m/s}
    - {name: w, unit: m/s}
    - {name: omega, unit: rad/s}
  equations:
    x: v*cos(psi) - w*sin(psi)
    y: v*sin(psi) + w*cos(psi)
    psi: omega
