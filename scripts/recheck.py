#!/usr/bin/env python3
"""Independent re-check of a certified design (decision 186).

    PYTHONPATH=build/python python3 scripts/recheck.py PROBLEM.yaml [--lp-sample K] [--samples N]
                                                       [--seed S] [--json OUT.json]

tubewalk designs PROBLEM (the Python module: Jacobian polytopes, LMI (9), tube sets, as
`tubewalk design`); everything after that is checked here with other code and another solver:
numpy for the model, its RK4 plant and its Jacobians, and HiGHS (SciPy's linprog) for every LP.
Nothing of tubewalk's checking code (its GLPK LPs, interval arithmetic, dual bounds) is used.

Each link of the certification chain, on the DESIGN.json and the polytope vertices:
  1. polytope: the QP's prediction Jacobian at N random reference points of each node (Euler
     Jacobian of the model plus the node's plant correction) lies in the convex hull of the node's
     vertices (an LP feasibility problem per point; the CrazyFlie longitudinal model and the slip
     unicycle, each written here again in numpy);
  2. W: N random true one-step errors of the RK4 plant (10 sub-steps) against that prediction,
     rho = f_p(x_ref + dx, u) + d - f_p(x_ref, u_ref) - J_ref [dx; u - u_ref], lie in W_i
     (the same models);
  3. Z_x: (A_v - B_v K_i) Z_i + W_i in Z_j for every vertex v of node i, every successor j and
     every row (common or per-node tube), one LP per (row, vertex); --lp-sample K checks K random
     (row, vertex, successor) triples instead, every row at least once when K allows;
  4. tightening: the stored tightened state bounds are no looser than dX minus the support of the
     tube, the stored input margins no smaller than the support of +-K_i over it;
  5. X_f: inside the tightened state set, its auxiliary law -K_i x inside dU minus the margins,
     and (A_v - B_v K_i) X_f(i) in X_f(j) for every vertex and successor (sampled like 3).
--scale-w F multiplies every W_i by F first: with F < 1 the W check must fail (the re-check can).
Prints a line per check and a verdict; exit 0 when every check holds, 1 when one fails, 2 on
bad input. Slack figures are max(LHS - RHS) (<= 0 holds); LP values are HiGHS's in double
precision, so a check holds when its slack is <= 1e-9 (1 + |RHS|).
"""
import argparse
import json
import sys

import numpy as np
from scipy.optimize import linprog

TOL = 1e-9


def support(c, H, h):
    """max c.x over {H x <= h} by HiGHS; raises on an empty or unbounded set."""
    r = linprog(-c, A_ub=H, b_ub=h, bounds=[(None, None)] * H.shape[1], method="highs")
    if r.status != 0:
        raise RuntimeError("support LP: " + r.message)
    return -r.fun


class Drone:
    """The CrazyFlie longitudinal model without Coriolis terms (examples/models/crazyflie.yaml),
    states [x z theta v_f v_u iz], inputs [T omega]."""

    def __init__(self, params, sample_time):
        if params.get("coriolis", 0):
            raise ValueError("the re-check implements the model without Coriolis terms only")
        self.m, self.g, self.h = params["mass"], params["gravity"], sample_time

    def f(self, X, U):
        th, vf, vu, z = X[:, 2], X[:, 3], X[:, 4], X[:, 1]
        c, s = np.cos(th), np.sin(th)
        return np.stack([vf * c + vu * s, -vf * s + vu * c, U[:, 1], self.g * s, U[:, 0] / self.m - self.g * c, z], axis=1)

    def plant(self, X, U, sub=10):
        dt = self.h / sub
        for _ in range(sub):
            k1 = self.f(X, U)
            k2 = self.f(X + 0.5 * dt * k1, U)
            k3 = self.f(X + 0.5 * dt * k2, U)
            k4 = self.f(X + dt * k3, U)
            X = X + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return X

    def prediction(self, X, U, C):
        """[A B] of the explicit-Euler design map at (X, U), plus the plant correction
        sum_j phi_j C_j, phi = (1, cos, sin, -v_f sin + v_u cos, -v_f cos - v_u sin, T, omega)."""
        n = X.shape[0]
        th, vf, vu = X[:, 2], X[:, 3], X[:, 4]
        c, s = np.cos(th), np.sin(th)
        J = np.zeros((n, 6, 8))
        J[:, 0, 2], J[:, 0, 3], J[:, 0, 4] = -vf * s + vu * c, c, s
        J[:, 1, 2], J[:, 1, 3], J[:, 1, 4] = -vf * c - vu * s, -s, c
        J[:, 3, 2], J[:, 4, 2], J[:, 5, 1] = self.g * c, self.g * s, 1.0
        J[:, 4, 6], J[:, 2, 7] = 1.0 / self.m, 1.0
        AB = self.h * J
        AB[:, np.arange(6), np.arange(6)] += 1.0
        if C is not None:
            phi = np.stack([np.ones(n), c, s, -vf * s + vu * c, -vf * c - vu * s, U[:, 0], U[:, 1]], axis=1)
            AB = AB + np.einsum("nj,jab->nab", phi, C.reshape(phi.shape[1], 6, 8))
        return AB


class SlipUnicycle:
    """The slip unicycle of examples/models/unicycle.yaml, states [x y psi], inputs [v w omega]."""

    def __init__(self, params, sample_time):
        self.h = sample_time

    def f(self, X, U):
        c, s = np.cos(X[:, 2]), np.sin(X[:, 2])
        return np.stack([U[:, 0] * c - U[:, 1] * s, U[:, 0] * s + U[:, 1] * c, U[:, 2]], axis=1)

    plant = Drone.plant

    def prediction(self, X, U, C):
        if C is not None:
            raise ValueError("the re-check has no plant correction for the slip unicycle")
        n = X.shape[0]
        c, s = np.cos(X[:, 2]), np.sin(X[:, 2])
        v, w = U[:, 0], U[:, 1]
        J = np.zeros((n, 3, 6))
        J[:, 0, 2], J[:, 1, 2] = -v * s - w * c, v * c - w * s
        J[:, 0, 3], J[:, 0, 4], J[:, 1, 3], J[:, 1, 4], J[:, 2, 5] = c, -s, s, c, 1.0
        AB = self.h * J
        AB[:, np.arange(3), np.arange(3)] += 1.0
        return AB


MODELS = {"crazyflie_longitudinal": Drone, "slip_unicycle": SlipUnicycle}


def draw(rng, lo, hi, n, corner):
    """Uniform in the box, each coordinate at a face with probability `corner`."""
    t = rng.random((n, len(lo)))
    v = lo + rng.random((n, len(lo))) * (hi - lo)
    return np.where(t < corner * 0.5, lo, np.where(t < corner, hi, v))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problem")
    ap.add_argument("--lp-sample", type=int, default=0, help="random LP triples per set check (0: every one)")
    ap.add_argument("--samples", type=int, default=20000, help="random points for the polytope and W checks")
    ap.add_argument("--hull-samples", type=int, default=500, help="random points for the polytope check")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--scale-w", type=float, default=1.0,
                    help="multiply every W_i by this before the checks (a self-test: 0.8 must fail)")
    a = ap.parse_args()
    import tubewalk

    try:
        prob = tubewalk.load_problem(a.problem)
    except tubewalk.InputError as e:
        print(e, file=sys.stderr)
        return 2
    des = tubewalk.design(prob)
    d = des.to_dict()
    rng = np.random.default_rng(a.seed)
    results = {"problem": a.problem, "certified_by_tubewalk": bool(d["certification"]["certified"]), "checks": []}
    ok = True

    def report(name, holds, detail):
        nonlocal ok
        ok = ok and bool(holds)
        results["checks"].append({"check": name, "holds": bool(holds), "detail": detail})
        print(("holds  " if holds else "FAILS  ") + name + ": " + detail, flush=True)

    S = d["sets"]
    if not S.get("computed") or "rpi" not in S:
        print("the design has no tube sets: nothing to re-check", file=sys.stderr)
        return 2
    nodes = {nd["id"]: nd for nd in d["nodes"]}
    for nd in nodes.values():
        for k in ("lower", "upper"):
            nd["disturbance"][k] = [a.scale_w * w for w in nd["disturbance"][k]]
    verts = des.vertices
    per_node = S.get("tube") == "per_node"
    H = np.array(S["rpi"]["H"])
    n = H.shape[1]
    tube = {i: (np.array(nd["tube_offsets"]) if per_node else np.array(S["rpi"]["h"])) for i, nd in nodes.items()}
    Xc = S["state_constraints"]
    HX, hX = np.array(Xc["H"]), np.array(Xc["h"])
    tight = {i: nd.get("tightened_state", S["tightened_state"]) for i, nd in nodes.items()}
    du_lo, du_hi = np.array(S["input_error"]["lower"]), np.array(S["input_error"]["upper"])
    U_lo, U_hi = np.array(S["input_limits"]["lower"]), np.array(S["input_limits"]["upper"])
    loops = {i: [np.asarray(A) - np.asarray(B) @ np.array(nodes[i]["K"]) for A, B in zip(*verts[i])] for i in nodes}

    # 1 and 2: the polytope and W, by sampling the model (the drone only).
    if d["model"] in MODELS and d["discretization"] == "euler" and d["substeps"] == 1:
        model = MODELS[d["model"]](d["model_parameters"], d["sample_time"])
        if not np.allclose(HX[:n], np.eye(n)):
            raise RuntimeError("the state constraints are not a box whose first rows are +e_i")
        dX = hX[:n]
        for i, nd in nodes.items():
            lo, hi = np.array(nd["region"]["lower"]), np.array(nd["region"]["upper"])
            Rlo, Rhi = lo + dX, hi - dX  # the reference region: region (-) dX
            bad = ~(np.isfinite(Rlo) & np.isfinite(Rhi)) | (Rlo > Rhi)
            mid = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
            Rlo, Rhi = np.where(bad, mid, Rlo), np.where(bad, mid, Rhi)
            uc = np.array(nd["u_center"])
            Ulo_r, Uhi_r = np.maximum(uc + du_lo, U_lo), np.minimum(uc + du_hi, U_hi)
            C = np.array(nd["jacobian_correction"]["C"]) if "jacobian_correction" in nd else None
            W_lo, W_hi = np.array(nd["disturbance"]["lower"]), np.array(nd["disturbance"]["upper"])
            given = [p for p in nd["disturbance_parts"] if p["method"] == "given"]
            D_lo = np.array(given[0]["lower"]) if given else np.zeros(n)
            D_hi = np.array(given[0]["upper"]) if given else np.zeros(n)
            # 1. hull membership of the prediction Jacobian
            A_v, B_v = (np.asarray(x) for x in verts[i])
            V = np.concatenate([A_v, B_v], axis=2).reshape(A_v.shape[0], -1).T  # (n(n+m), v)
            xr = draw(rng, Rlo, Rhi, a.hull_samples, 0.3)
            ur = draw(rng, Ulo_r, Uhi_r, a.hull_samples, 0.3)
            J = model.prediction(xr, ur, C).reshape(a.hull_samples, -1)
            A_eq = np.vstack([V, np.ones((1, V.shape[1]))])
            outside = 0
            for k in range(a.hull_samples):
                r = linprog(np.zeros(V.shape[1]), A_eq=A_eq, b_eq=np.append(J[k], 1.0), bounds=[(0, None)] * V.shape[1],
                            method="highs")
                outside += r.status != 0
            report(f"node {i}: prediction Jacobians in the polytope", outside == 0,
                   f"{a.hull_samples} reference points, {outside} outside the hull of {V.shape[1]} vertices")
            # 2. W against true one-step errors of the RK4 plant
            out, worst, reach = 0, -np.inf, np.zeros(n)
            done = 0
            while done < a.samples:
                k = min(50000, a.samples - done)
                done += k
                xr = draw(rng, Rlo, Rhi, k, 0.3)
                ur = draw(rng, Ulo_r, Uhi_r, k, 0.3)
                dx = draw(rng, -dX, dX, k, 0.3)
                u = np.clip(ur + draw(rng, du_lo, du_hi, k, 0.3), U_lo, U_hi)
                dd = draw(rng, D_lo, D_hi, k, 0.5)
                pred = np.einsum("nab,nb->na", model.prediction(xr, ur, C), np.concatenate([dx, u - ur], axis=1))
                rho = model.plant(xr + dx, u) + dd - model.plant(xr, ur) - pred
                # rounding of this evaluation: a few ulp of the state's magnitude
                slack = np.maximum(rho - W_hi, W_lo - rho)
                out += int((slack > 1e-12).any(axis=1).sum())
                worst = max(worst, float(slack.max()))
                bound = np.maximum(np.abs(W_lo), np.abs(W_hi))
                reach = np.maximum(reach, (np.abs(rho) / np.where(bound > 0, bound, np.inf)).max(axis=0))
            report(f"node {i}: W bounds the RK4 plant's one-step error", out == 0,
                   f"{a.samples} samples, {out} outside, worst slack {worst:.3g}; largest |rho|/bound per state "
                   + " ".join(f"{r:.3f}" for r in reach))
    else:
        report("polytope and W", False, f"not re-checked: model {d['model']} ({d['discretization']}) has no "
               "independent implementation in scripts/recheck.py")

    def triples(rows, succ_of):
        """(node, vertex, successor, row) to check: all, or a random sample covering every row."""
        allt = [(i, v, j) for i in nodes for v in range(len(loops[i])) for j in succ_of(i)]
        if a.lp_sample <= 0 or a.lp_sample >= len(allt) * rows:
            return [(i, v, j, r) for (i, v, j) in allt for r in range(rows)]
        picks = [allt[t] for t in rng.integers(0, len(allt), a.lp_sample)]
        return [(i, v, j, int(r)) for (i, v, j), r in zip(picks, np.resize(rng.permutation(rows), a.lp_sample))]

    # 3. the tube's invariance
    worst, cnt = -np.inf, 0
    for i, v, j, r in triples(H.shape[0], lambda i: nodes[i]["successors"]):
        W_lo, W_hi = np.array(nodes[i]["disturbance"]["lower"]), np.array(nodes[i]["disturbance"]["upper"])
        c = H[r] @ loops[i][v]
        lhs = support(c, H, tube[i]) + np.sum(np.maximum(H[r] * W_lo, H[r] * W_hi))
        worst = max(worst, (lhs - tube[j][r]) / (1 + abs(tube[j][r])))
        cnt += 1
    report("Z_x: Phi Z_i + W_i in Z_j on every edge" + (" (per-node tubes)" if per_node else ""), worst <= TOL,
           f"{cnt} LPs, worst relative slack {worst:.3g}")
    # 4. tightening
    worst_s, worst_u = -np.inf, -np.inf
    for i, nd in nodes.items():
        Ht, ht = np.array(tight[i]["H"]), np.array(tight[i]["h"])
        for r in range(len(ht)):
            row = np.where(np.all(np.isclose(HX, Ht[r]), axis=1))[0]
            if len(row) != 1:
                raise RuntimeError("a tightened state row that is not a row of the state constraints")
            worst_s = max(worst_s, ht[r] - (hX[row[0]] - support(Ht[r], H, tube[i])))
        K = np.array(nd["K"])
        m = K.shape[0]
        t = np.array(nd["input_tightening"])  # [lower margins; upper margins] of u - u_ref = ubar - K e
        for q in range(m):
            worst_u = max(worst_u, support(K[q], H, tube[i]) - t[q], support(-K[q], H, tube[i]) - t[m + q])
    report("tightened state no looser than dX minus the tube", worst_s <= TOL, f"worst {worst_s:.3g}")
    report("input margins cover +-K_i over the tube", worst_u <= TOL, f"worst support - margin {worst_u:.3g}")
    # 5. the terminal sets
    Xf = {i: (np.array(nd["terminal_set"]["H"]), np.array(nd["terminal_set"]["h"])) for i, nd in nodes.items()}
    worst_s, worst_u = -np.inf, -np.inf
    for i, nd in nodes.items():
        Hf, hf = Xf[i]
        Ht, ht = np.array(tight[i]["H"]), np.array(tight[i]["h"])
        worst_s = max(worst_s, max(support(Ht[r], Hf, hf) - ht[r] for r in range(len(ht))))
        K = np.array(nd["K"])
        m = K.shape[0]
        t = np.array(nd["input_tightening"])
        for q in range(m):  # ubar = -K x within [du_lo + lower margin, du_hi - upper margin]
            worst_u = max(worst_u, support(-K[q], Hf, hf) - (du_hi[q] - t[m + q]),
                          (du_lo[q] + t[q]) + support(K[q], Hf, hf))
    report("X_f inside the tightened state set", worst_s <= TOL, f"worst support - bound {worst_s:.3g}")
    report("X_f: the auxiliary law within dU minus the margins", worst_u <= TOL, f"worst {worst_u:.3g}")
    rows_max = max(len(Xf[i][1]) for i in nodes)
    worst, cnt = -np.inf, 0
    for i, v, j, r in triples(rows_max, lambda i: nodes[i]["successors"]):
        Hj, hj = Xf[j]
        if r >= len(hj):
            continue
        lhs = support(Hj[r] @ loops[i][v], *Xf[i])
        worst = max(worst, (lhs - hj[r]) / (1 + abs(hj[r])))
        cnt += 1
    report("X_f: Phi X_f(i) in X_f(j) on every edge", worst <= TOL, f"{cnt} LPs, worst relative slack {worst:.3g}")

    results["holds"] = bool(ok)
    print(("RE-CHECK HOLDS" if ok else "RE-CHECK FAILS") + f" ({a.problem}; tubewalk says certified: "
          f"{str(results['certified_by_tubewalk']).lower()})")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
