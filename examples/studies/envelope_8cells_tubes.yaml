# Common vs per-node tubes on the paper's graph (issue 13, items 3 and 4; decisions 131, 133): nodes
# {7, 0, 1} of the 8-cell pitch ring with tube sets (examples/problems/crazyflie_8cells_tube.yaml,
# a path graph 7 <-> 0 <-> 1 without a 7 <-> 1 edge). The grid axis sets.tube runs every search of
# the envelope once with one tube Z_x for all nodes and once with per-node tubes Z_i (same
# template rows, offsets per node, Phi Z_i + W_i in Z_j proved on every edge), both with the plant
# correction of the Jacobian polytopes (design.plant_correction, decision 106).
# Run (docs/results.md, "Per-node tubes"):
#   build/bin/tubewalk study examples/studies/envelope_8cells_tubes.yaml --out out/envelope_8cells_tubes
type: envelope
title: paper's graph {7, 0, 1} - common vs per-node tubes
problem: ../problems/crazyflie_8cells_tube.yaml
disturbance: {lower: 0.01, upper: 10, tolerance: 0.25, log: true}
speed: {lower: 0.1, upper: 4, tolerance: 0.25, log: true}
grid:
  - {parameter: sets.tube, values: [common, per_node]}
  - {parameter: design.plant_correction, values: [true]}   # as in the "Per-node tubes" comparison
time_limit: 300        # seconds per design; a design stopped by it counts as not certified
