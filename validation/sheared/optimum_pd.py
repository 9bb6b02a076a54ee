#!/usr/bin/python3
"""The optimum pitch ratio p/d of the campaign conveyor: the sheared-flow model, the rigid plug, the DEM.

  /usr/bin/python3 validation/sheared/optimum_pd.py SCREWFLOW > validation/sheared/optimum_pd.md

For screw (shaft and flight) friction 0, 0.3 and 0.5 on the campaign's conveyor
(validation/campaign/pd1_mu<mu>/case.toml; optimize varies geometry.pitch_ratio, everything else as the DEM
ran it):
  - sheared model: `SCREWFLOW optimize CASE --set model.kinematics=sheared --json` (maximum discharge, which at
    fixed barrel, shaft and fill is the maximum of V_a; the default bounds 0.2 ... 8, 41-point grid then
    BOBYQA); the bulk rheology comes from the rheology table by the case's [dem] particles;
  - rigid plug: `SCREWFLOW optimize CASE --json` (default kinematics, the case's closure, contact friction);
  - DEM: the campaign's V_a/(omega r_b) at p/d = 1 ... 5 (seed 1 and the seed-2 replica averaged) and the
    points between them in validation/optimum/ (p/d 2.5, 3.5 frictionless; 1.5, 2.5 with friction; two
    replicas each, validation/optimum/run_points.sh). The estimator: the vertex of the parabola through the
    largest mean value and its two neighbours in p/d, which with the extra points are 0.5 apart. Its standard
    error by Monte Carlo: each of the three values drawn from a normal distribution about its mean with its
    standard error (two replicas: the larger of |a - b| / 2 and the combined block standard error / 2),
    20000 draws, the standard deviation of the vertex. Also shown: the vertex of each replica on its own, the
    same estimator on the whole-p/d points alone (the grid of the campaign), and the maximum of the natural
    cubic spline through all the means (the paper's interpolation) as a check on the estimator.
  - the estimator's bias: a parabola through three points is biased for a skewed peak (for the frictionless
    rigid plug's pi x / (x^2 + pi^2) it gives 3.27 against the exact pi from whole p/d, 3.16 from points 0.5
    apart). The sheared model is therefore also solved at the same three p/d (`solve`) and put through the
    same estimator: its estimate minus its `optimize` optimum is the bias for a curve of the model's shape,
    and "DEM, bias-corrected" is the DEM estimate minus that bias (equivalently: the model and the DEM
    compared through the same estimator).
"""
import json
import math
import os
import subprocess
import sys

import numpy as np

from dem_files import read_summary, summary_path

HERE = os.path.dirname(os.path.abspath(__file__))
CAMPAIGN = os.path.normpath(os.path.join(HERE, "..", "campaign"))
POINTS = os.path.normpath(os.path.join(HERE, "..", "optimum"))
MUS = ("0", "0.3", "0.5")
PDS = (1, 2, 3, 4, 5)


def pd_name(pd):
    return f"{pd:g}"


def load(name):
    """The replicas' (V_a, block standard error) of one DEM point: the campaign's seed 1 and seed 2 runs, or
    the replica directories of a point in validation/optimum/."""
    out = []
    for d in (os.path.join(CAMPAIGN, name), os.path.join(CAMPAIGN, "seed2", name)):
        if os.path.exists(summary_path(d)):
            s = read_summary(d)
            out.append((s["scaled_axial_velocity"], s["scaled_axial_velocity_stderr"]))
    if out:
        return out
    k = 0
    while os.path.exists(summary_path(os.path.join(POINTS, name, f"replica_{k}"))):
        s = read_summary(os.path.join(POINTS, name, f"replica_{k}"))
        out.append((s["scaled_axial_velocity"], s["scaled_axial_velocity_stderr"]))
        k += 1
    return out


def dem_points(mu):
    """Every DEM point of one screw friction, sorted by p/d: [(p/d, replicas)]."""
    pts = [(float(pd), load(f"pd{pd}_mu{mu}")) for pd in PDS]
    if os.path.isdir(POINTS):
        for d in sorted(os.listdir(POINTS)):
            if d.endswith(f"_mu{mu}") and d.startswith("pd"):
                pd = float(d[2:-len(f"_mu{mu}")])
                if pd not in PDS:
                    pts.append((pd, load(d)))
    return sorted(p for p in pts if p[1])


def mean_se(reps):
    mean = sum(v for v, _ in reps) / len(reps)
    if len(reps) == 2:
        se = max(abs(reps[0][0] - reps[1][0]) / 2, math.hypot(reps[0][1], reps[1][1]) / 2)
    else:
        se = reps[0][1]
    return mean, se


def peak_triple(xs, means):
    """Indices of the largest mean and its two neighbours (moved inwards at the ends)."""
    k = int(np.argmax(means))
    k = min(max(k, 1), len(xs) - 2)
    return [k - 1, k, k + 1]


def vertex(x, y):
    """Abscissa of the extremum of the parabola through three points."""
    (x0, x1, x2), (y0, y1, y2) = x, y
    num = (x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0)
    den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0)
    return x1 - 0.5 * num / den


def spline_max(x, y):
    """Maximum of the natural cubic spline through (x, y), on a fine grid."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    h = np.diff(x)
    a = np.zeros((n, n))
    b = np.zeros(n)
    a[0, 0] = a[-1, -1] = 1.0
    for i in range(1, n - 1):
        a[i, i - 1], a[i, i], a[i, i + 1] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        b[i] = 6 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    m = np.linalg.solve(a, b)
    ts = np.linspace(x[0], x[-1], 4001)
    i = np.clip(np.searchsorted(x, ts) - 1, 0, n - 2)
    u, w = x[i + 1] - ts, ts - x[i]
    s = (m[i] * u ** 3 + m[i + 1] * w ** 3) / (6 * h[i]) + (y[i] / h[i] - m[i] * h[i] / 6) * u \
        + (y[i + 1] / h[i] - m[i + 1] * h[i] / 6) * w
    return float(ts[np.argmax(s)])


def solve_va(exe, case, pd, sets):
    cmd = [exe, "solve", case, "--set", f"geometry.pitch_ratio={pd}", *sets, "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if not p.stdout.strip():
        raise SystemExit(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    return json.loads(p.stdout)["scaled_axial_velocity"]


def optimize(exe, case, sets):
    cmd = [exe, "optimize", case, *sets, "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if not p.stdout.strip():
        raise SystemExit(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    r = json.loads(p.stdout)
    return r


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: optimum_pd.py SCREWFLOW")
    exe = sys.argv[1]
    rng = np.random.default_rng(20261215)
    print("# Optimum pitch ratio: sheared-flow model, rigid plug and DEM")
    print()
    print("command: `/usr/bin/python3 validation/sheared/optimum_pd.py build/screwflow > "
          "validation/sheared/optimum_pd.md` (estimators and options in the script's header)")
    print()
    print("| screw friction | DEM V_a/(ω r_b) by p/d (mean of 2 replicas) | parabola through p/d | "
          "DEM optimum (parabola) ± se | seed 1 / seed 2 alone | whole p/d only | spline max | sheared optimum | "
          "sheared V_a/(ω r_b) there | sheared − DEM | sheared at the parabola's p/d | its parabola estimate (bias) | "
          "DEM, bias-corrected | sheared − corrected DEM | within 0.1 of both | rigid plug optimum (status) | "
          "rigid − corrected DEM |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for mu in MUS:
        pts = dem_points(mu)
        xs_all = [x for x, _ in pts]
        reps = [r for _, r in pts]
        stats = [mean_se(r) for r in reps]
        mean = [m for m, _ in stats]
        se = [e for _, e in stats]
        idx = peak_triple(xs_all, mean)
        xs = [xs_all[i] for i in idx]
        x_dem = vertex(xs, [mean[i] for i in idx])
        draws = rng.normal([mean[i] for i in idx], [se[i] for i in idx], size=(20000, 3))
        vs = np.array([vertex(xs, d) for d in draws])
        vs = vs[np.isfinite(vs)]
        x_se = float(np.std(vs))
        alone = []
        for j in range(2):
            if all(len(reps[i]) > j for i in idx):
                alone.append(f"{vertex(xs, [reps[i][j][0] for i in idx]):.2f}")
        whole = [i for i, x in enumerate(xs_all) if x in PDS]
        widx = [whole[i] for i in peak_triple([xs_all[i] for i in whole], [mean[i] for i in whole])]
        x_whole = vertex([xs_all[i] for i in widx], [mean[i] for i in widx])
        x_spl = spline_max(xs_all, mean)
        case = os.path.join(CAMPAIGN, f"pd1_mu{mu}", "case.toml")
        sh = optimize(exe, case, ["--set", "model.kinematics=sheared"])
        rp = optimize(exe, case, [])
        x_sh = sh["optimum"]["pitch_ratio"]
        va_m = [solve_va(exe, case, x, ["--set", "model.kinematics=sheared"]) for x in xs]
        x_sh_est = vertex(xs, va_m)
        bias = x_sh_est - x_sh
        x_dem_c = x_dem - bias
        x_rp = rp["optimum"]["pitch_ratio"]
        va_sh = sh["result"]["scaled_axial_velocity"]
        dem_txt = ", ".join(f"{x:g}: {m:.4f}" for x, m in zip(xs_all, mean))
        print(f"| {mu} | {dem_txt} | {', '.join(f'{x:g}' for x in xs)} | {x_dem:.2f} ± {x_se:.2f} | "
              f"{' / '.join(alone)} | {x_whole:.2f} | {x_spl:.2f} | "
              f"{x_sh:.2f} ({sh['result']['status']}, {sh['evaluations']} evaluations) | {va_sh:.4f} | "
              f"{x_sh - x_dem:+.2f} | {', '.join(f'{v:.4f}' for v in va_m)} | {x_sh_est:.2f} ({bias:+.2f}) | "
              f"{x_dem_c:.2f} ± {x_se:.2f} | {x_sh - x_dem_c:+.2f} | "
              f"{'yes' if abs(x_sh - x_dem) <= 0.1 and abs(x_sh - x_dem_c) <= 0.1 else 'no'} | "
              f"{x_rp:.2f} ({rp['result']['status']}) | {x_rp - x_dem_c:+.2f} |")
        sys.stdout.flush()
    print()
    print("The sheared model's message at its optimum is in its JSON (`optimize --json`); the rigid plug's closure is "
          "the case's `[model] closure` with the contact friction, the default of `solve`.")


if __name__ == "__main__":
    main()
