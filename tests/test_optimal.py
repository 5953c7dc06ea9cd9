"""Optimal designs over a constrained region (rsm_tune.optimal, through rsm_tune.makedesign.optimal and campaigns)."""
import json

import numpy as np
import pytest

from rsm_tune.factors import Factor
from rsm_tune.makedesign import optimal
from tests.conftest import run_cli

FACTORS = [Factor("k_att", 10, 50), Factor("k_rep", 6, 30)]
CONSTRAINTS = ["k_rep <= 0.8 * k_att + 2", "k_att + k_rep <= 70"]


def _quadratic(x1, x2):
    """The quadratic model's columns, written out here (not the package's terms)."""
    return np.column_stack([np.ones_like(x1), x1, x2, x1 * x2, x1 ** 2, x2 ** 2])


def _inside(a, r, tol=1e-9):
    """The two constraints in actual units, written out here."""
    return (r <= 0.8 * a + 2 + tol) & (a + r <= 70 + tol)


def _criterion(X):
    return np.linalg.det(X.T @ X) ** (1 / X.shape[1])


def _reference_exchange(F, n, seed, starts=5):
    """A plain Fedorov exchange (every design point against every candidate, determinants computed directly)."""
    rng = np.random.default_rng(seed)
    best, best_det = None, -np.inf
    for _ in range(starts):
        chosen = list(rng.choice(len(F), n, replace=False))
        while np.linalg.matrix_rank(F[chosen]) < F.shape[1]:
            chosen = list(rng.choice(len(F), n, replace=False))
        det = np.linalg.det(F[chosen].T @ F[chosen])
        improved = True
        while improved:
            improved = False
            for pos in range(n):
                rest = F[chosen[:pos] + chosen[pos + 1:]]
                M = rest.T @ rest
                dets = np.linalg.det(M[None, :, :] + F[:, :, None] * F[:, None, :])
                dets[chosen] = -np.inf
                j = int(np.argmax(dets))
                if dets[j] > det * (1 + 1e-9):
                    chosen[pos], det, improved = j, dets[j], True
        if det > best_det:
            best, best_det = chosen, det
    return F[best]


def test_a_constrained_d_optimal_design_keeps_the_constraints_and_reaches_a_fine_grid_s_optimum():
    spec = {"type": "optimal", "criterion": "D", "runs": 12, "model": "quadratic", "constraints": CONSTRAINTS,
            "seed": 5}
    d = optimal(FACTORS, spec)
    assert len(d) == 12 and np.all(_inside(d.k_att.to_numpy(), d.k_rep.to_numpy()))
    assert d.k_att.between(10, 50).all() and d.k_rep.between(6, 30).all()
    X = _quadratic(d.k_att_coded.to_numpy(), d.k_rep_coded.to_numpy())
    # an independent exchange over a fine grid (41 x 41 in actual units) of the same region
    a, r = np.meshgrid(np.linspace(10, 50, 41), np.linspace(6, 30, 41))
    a, r = a.ravel(), r.ravel()
    keep = _inside(a, r)
    grid = _quadratic((a[keep] - 30) / 20, (r[keep] - 18) / 12)
    reference = _criterion(_reference_exchange(grid, 12, seed=1))
    assert _criterion(X) >= 0.97 * reference
    again = optimal(FACTORS, spec)
    assert again.equals(d)  # the same seed, the same design


def test_replicates_repeat_the_points_of_highest_leverage():
    spec = {"type": "optimal", "runs": 11, "model": "quadratic", "constraints": CONSTRAINTS,
            "replicates_for_lack_of_fit": 3, "seed": 2}
    d = optimal(FACTORS, spec)
    assert list(d.point_type) == ["optimal"] * 8 + ["replicate"] * 3
    pts = d[["k_att_coded", "k_rep_coded"]].to_numpy()
    X = _quadratic(pts[:8, 0], pts[:8, 1])
    h = np.diag(X @ np.linalg.inv(X.T @ X) @ X.T)
    top = {tuple(np.round(pts[i], 9)) for i in np.argsort(-h)[:3]}
    assert {tuple(np.round(p, 9)) for p in pts[8:]} == top


def test_i_and_a_optimal_designs_beat_the_d_optimal_one_on_their_own_criterion():
    designs = {c: optimal(FACTORS, {"type": "optimal", "criterion": c, "runs": 10, "model": "quadratic",
                                    "constraints": CONSTRAINTS, "seed": 1}) for c in "DIA"}
    rng = np.random.default_rng(0)
    a, r = rng.uniform(10, 50, 20000), rng.uniform(6, 30, 20000)
    keep = _inside(a, r)
    S = _quadratic((a[keep] - 30) / 20, (r[keep] - 18) / 12)
    score = {}
    for c, d in designs.items():
        assert np.all(_inside(d.k_att.to_numpy(), d.k_rep.to_numpy()))
        X = _quadratic(d.k_att_coded.to_numpy(), d.k_rep_coded.to_numpy())
        C = np.linalg.inv(X.T @ X)
        score[c] = {"I": np.mean(np.einsum("ij,jk,ik->i", S, C, S)), "A": np.trace(C)}
    assert score["I"]["I"] <= score["D"]["I"] * 1.001
    assert score["A"]["A"] <= score["D"]["A"] * 1.001


def _campaign(write_yaml, tmp_path, design, factors=None):
    (tmp_path / "toy_opt.py").write_text("def evaluate(p):\n    return {'y': p['k_att'] - p['k_rep']}\n")
    return write_yaml({"name": "opt", "target": "toy_opt:evaluate",
                       "factors": factors or [{"name": "k_att", "low": 10, "high": 50},
                                              {"name": "k_rep", "low": 6, "high": 30}],
                       "design": {"type": "optimal", **design}, "responses": [{"name": "y", "goal": "maximize"}],
                       "output": "out"}, "opt.yaml")


@pytest.mark.parametrize("design, says", [
    ({"constraints": ["k_att + k_rep >= 100"]}, "design.constraints[0]: 'k_att + k_rep >= 100' leaves no point"),
    ({"constraints": ["k_rep <= 30", "k_att >= 50"]}, "design.constraints[1]: 'k_att >= 50' leaves 5 candidate"),
    ({"constraints": ["k_att * k_rep <= 3"]}, "design.constraints[0]: 'k_att * k_rep <= 3': a product"),
    ({"constraints": ["__import__('os').system('echo hi') <= 1"]}, "design.constraints[0]: "),
    ({"constraints": ["k_at <= 3"]}, "unknown factor 'k_at' (known: k_att, k_rep)"),
    ({"runs": 7, "replicates_for_lack_of_fit": 2}, "design.runs: 7 runs less 2 replicate(s) leave 5 points"),
    ({"center": 3}, "design: an optimal design takes no center"),
    ({"criterion": "E"}, "design.criterion"),
])
def test_a_bad_optimal_design_is_one_line_naming_the_file_and_the_field(write_yaml, tmp_path, design, says):
    path = _campaign(write_yaml, tmp_path, design)
    res = run_cli("design", path)
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and res.stderr.startswith(f"error: {path}: ") and says in res.stderr, \
        res.stderr
    assert "hi" not in res.stdout


def test_optimal_fields_belong_to_an_optimal_design(write_yaml, tmp_path):
    path = _campaign(write_yaml, tmp_path, {})
    import yaml
    data = yaml.safe_load(path.read_text())
    data["design"] = {"type": "ccd", "constraints": ["k_att <= 40"]}
    path.write_text(yaml.safe_dump(data))
    res = run_cli("design", path)
    assert res.returncode == 2 and "constraints belongs to an optimal design" in res.stderr


def test_a_constrained_campaign_with_a_discrete_factor_runs_end_to_end(write_yaml, tmp_path, monkeypatch):
    import yaml

    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    (tmp_path / "toy_discrete.py").write_text(
        "def evaluate(p):\n"
        "    return {'y': 100 - ((p['max_iterations'] - 1530) / 950) ** 2 - ((p['range'] - 6) / 2.5) ** 2}\n")
    path = write_yaml({"name": "discrete", "target": "toy_discrete:evaluate",
                       "factors": [{"name": "max_iterations", "low": 100, "high": 2000, "step": 100},
                                   {"name": "range", "low": 0, "high": 5}],
                       "design": {"type": "optimal", "criterion": "I", "runs": 12, "model": "quadratic",
                                  "constraints": ["range <= 0.002 * max_iterations + 1"],
                                  "replicates_for_lack_of_fit": 2, "seed": 4},
                       "responses": [{"name": "y", "goal": "maximize"}], "output": "out"}, "discrete.yaml")
    res = run_cli("run", path)
    assert res.returncode == 0, res.stderr
    out = tmp_path / "out"
    optimum = json.loads((out / "optimum.json").read_text())
    allowed = set(range(100, 2001, 100))
    for s in optimum["solutions"]:  # every solution keeps the constraint
        assert s["factors_actual"]["range"] <= 0.002 * s["factors_actual"]["max_iterations"] + 1 + 1e-6
    best = optimum["solutions"][0]["factors_actual"]
    rounded = optimum["rounded"]["max_iterations"]
    assert rounded["to"] == best["max_iterations"] and best["max_iterations"] in allowed
    assert abs(rounded["from"] - rounded["to"]) <= 100
    # the unconstrained top (1530, 6) lies outside the box and the constraint: the optimum is on the plane
    assert best["range"] == pytest.approx(min(5.0, 0.002 * best["max_iterations"] + 1), abs=1e-3)
    tuned = yaml.safe_load((out / "tuned.yaml").read_text())
    assert tuned["params"]["max_iterations"] == best["max_iterations"]
    runs = json.loads(run_cli("design", path, "--format", "json").stdout)["runs"]
    assert {r["max_iterations"] for r in runs} <= allowed
    assert (out / "report.md").is_file()
    ev = run_cli("evaluate", path, "--format", "json")
    assert ev.returncode == 0 and json.loads(ev.stdout)["df"]["pure_error"] >= 2
    inside = json.loads(run_cli("predict", out, "--at", "max_iterations=1500,range=3", "--format", "json").stdout)
    beyond = json.loads(run_cli("predict", out, "--at", "max_iterations=500,range=5", "--format", "json").stdout)
    assert inside["outside"] is False and beyond["outside"] is True  # 5 > 0.002 * 500 + 1: past the constraint
    res = run_cli("recentre", out, "--at", "optimum", "--shrink", "0.5", "--out", tmp_path / "next.yaml")
    assert res.returncode == 0, res.stderr  # a discrete factor's new low and high stay on its grid of 100s
    low, high = (yaml.safe_load((tmp_path / "next.yaml").read_text())["factors"][0][k] for k in ("low", "high"))
    assert low % 100 == 0 and high % 100 == 0 and high > low


def test_the_hash_of_a_campaign_without_the_new_fields_is_unchanged():
    from rsm_tune.designspec import DesignSpec
    from rsm_tune.factorspec import FactorSpec

    assert set(DesignSpec().identity()) == {"type", "alpha", "center", "levels", "randomize", "seed"}
    assert set(FactorSpec(name="x", low=0, high=1).identity()) == {"name", "low", "high", "symbol", "units"}
    assert FactorSpec(name="x", values=[3, 1, 2]).allowed() == (1.0, 2.0, 3.0)


def _brute_force(F, n, criterion, W):
    """The best criterion over every set of ``n`` distinct candidates (a saturated design's points are distinct:
    a repeat makes X'X singular), each determinant and inverse computed directly."""
    from itertools import combinations
    X = F[np.array(list(combinations(range(len(F)), n)))]
    M = np.einsum("sni,snj->sij", X, X)
    ok = np.linalg.matrix_rank(M) == F.shape[1]
    if criterion == "D":
        return np.max(np.linalg.slogdet(M[ok])[1])
    Minv = np.linalg.inv(M[ok])
    return np.max(-np.trace(Minv if criterion == "A" else W @ Minv, axis1=1, axis2=2))


def _grid_quadratic(levels):
    g = np.linspace(-1, 1, levels)
    Z = np.array([(a, b) for a in g for b in g])
    return _quadratic(Z[:, 0], Z[:, 1])


@pytest.mark.parametrize("levels, criterion", [(3, "D"), (4, "D"), (3, "A"), (3, "I"), (4, "I")])
def test_a_saturated_design_reaches_the_brute_force_optimum(levels, criterion):
    """Issue 34 (Design-Expert's answers): 6 runs for the 6 terms of the two-factor quadratic, every point's
    leverage 1; the exchange used to keep its random start (no point could leave)."""
    from rsm_tune.exchange import exchange
    F = _grid_quadratic(levels)
    fine = np.linspace(-1, 1, 41)
    S = np.array([(a, b) for a in fine for b in fine])
    S = _quadratic(S[:, 0], S[:, 1])
    W = S.T @ S / len(S)
    best = _brute_force(F, 6, criterion, W)
    for seed in range(3):
        X = F[exchange(F, 6, criterion, W, seed)]
        M = X.T @ X
        value = (np.linalg.slogdet(M)[1] if criterion == "D"
                 else -np.trace(np.linalg.inv(M) if criterion == "A" else W @ np.linalg.inv(M)))
        assert value == pytest.approx(best, rel=1e-9, abs=1e-9)


def test_a_saturated_a_optimal_design_on_a_finer_grid_is_near_the_brute_force_optimum():
    """Issue 34: on a 4 x 4 grid the A criterion has local optima the exchange may stop at (as any exchange
    may): within 10 % of the brute-force optimum for every seed, and at it for most."""
    from rsm_tune.exchange import exchange
    F = _grid_quadratic(4)
    best = -_brute_force(F, 6, "A", None)
    traces = [np.trace(np.linalg.inv(F[c].T @ F[c])) for c in (exchange(F, 6, "A", None, s) for s in range(5))]
    assert max(traces) <= best / 0.9
    assert sum(t == pytest.approx(best, rel=1e-9) for t in traces) >= 3


def test_points_as_many_as_the_terms_after_the_replicates_are_optimal_too():
    """Issue 34: 3 factors, 14 runs with 4 replicates (10 points for the 10 quadratic terms) had D-efficiency
    13.7 % against 43.0 % with 15 runs (the 10 points were the random start); now about 39 %."""
    from rsm_tune.factors import Factor as F_

    def d_efficiency(runs):
        design = optimal([F_(n, 0, 1) for n in "abc"], {"runs": runs, "replicates_for_lack_of_fit": 4, "seed": 0})
        a, b, c = design[[f"{n}_coded" for n in "abc"]].to_numpy().T
        X = np.column_stack([np.ones(runs), a, b, c, a * b, a * c, b * c, a ** 2, b ** 2, c ** 2])
        return np.linalg.det(X.T @ X / runs) ** (1 / 10)

    assert d_efficiency(14) > 0.85 * d_efficiency(15)


def test_a_large_d_optimal_design_has_the_published_weights():
    """Issue 35 item 5: the exchange is rank-one and rank-two updates (it recomputed its matrices every step:
    10,000 runs gave no answer in 2 minutes). 2,000 runs of the two-factor quadratic reach the D-optimal
    continuous design of Atkinson and Donev (Optimum Experimental Designs, table 11.5): weight 0.1458 at each
    corner, 0.0802 at each edge's centre, 0.0960 at the centre."""
    from rsm_tune.factors import Factor as F_
    pts = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)], dtype=float)
    w = np.array([{2: 0.1458, 1: 0.0802, 0: 0.0960}[int(abs(a) + abs(b))] for a, b in pts])
    X = _quadratic(pts[:, 0], pts[:, 1])
    published = np.linalg.slogdet((X * w[:, None]).T @ X)[1]
    design = optimal([F_("a", 0, 1), F_("b", 0, 1)], {"runs": 2000, "seed": 0})
    X = _quadratic(design["a_coded"].to_numpy(), design["b_coded"].to_numpy())
    assert np.linalg.slogdet(X.T @ X / 2000)[1] == pytest.approx(published, abs=1e-3)


def test_the_default_grid_is_coarsened_to_stay_within_the_exchange_s_bound():
    """Issue 35 item 5: 6 factors, 10,000 runs of the quadratic's 28 columns: 5 levels (15,625 points) would
    be 4.4e9 steps of work; 3 levels keep it within MAX_WORK."""
    from rsm_tune.optimal import MAX_WORK, grid_levels
    assert grid_levels(6, None, 10_000 * 28) == 3 and 3 ** 6 * 10_000 * 28 <= MAX_WORK < 4 ** 6 * 10_000 * 28
    assert grid_levels(6, None, 30 * 28) == 5 and grid_levels(6, 4, 10_000 * 28) == 4
