#!/usr/bin/env python3
"""The DEM screw's mobilised wall friction against the lateral stress ratios next to each wall.

usage: wall_stress_ratio.py [--depth=K] [--cells=N] DIR [DIR ...]

Each DIR is a `screwflow dem CASE --out DIR` result (a plain run, or a `--replicas N` set whose
replica_<k>/ directories are then read one by one) with walls.csv and a fields.csv that has the
stress tensor columns (sigma_rr_pa ... sigma_tz_pa, local cylindrical basis, compression > 0).
The case (pitch, radii, speed, flight thickness) is read from DIR/case.toml.

Per wall band:
  - the mobilised friction mu = sum shear / sum pressure of the walls.csv bins in the band (the
    shear along the material's motion over the wall, as the run measured it);
  - in the map cells next to that wall (barrel: the outermost radial bin; shaft: the innermost;
    trailing, pushing flight: the last zeta bin, zeta -> p; leading flight: the first), the
    volume-weighted mean stress tensor, expressed in the wall's basis: n the wall normal (e_r at
    barrel and shaft; the helicoid's normal (e_z + (h/r) e_theta) / sqrt(1 + h^2/r^2) at the
    flights), s the slip direction (the cells' mean velocity relative to the wall, projected on the
    wall plane; the barrel is at rest, the shaft and flights turn at omega, their velocity taken at
    the wall surface: omega r_s e_theta at the shaft, omega r e_theta at the flight), p = n x s;
    K = sigma_ss / sigma_nn, K_perp = sigma_pp / sigma_nn, K_mean = (K + K_perp) / 2 (the
    mean tangential normal stress over sigma_nn, independent of s), and the bulk's own ratio
    |sigma_ns| / sigma_nn in the same cells.
Barrel and shaft: bands of zeta (the walls.csv bins and the map's channel bins paired two by two,
8 bands from the leading flight, zeta = 0, to the trailing one, zeta = p); flights: the radial
bins. --depth=K takes the K-th cell from each wall instead of the one next to it (K = 1), and
--cells=N pools N cells from there on (the barrel's radial bins are about half a particle thick,
so the per-particle stress they hold is layered: --cells=2 is the first particle layer). The
slip speed is |u| / (omega r_b), u the cells' velocity relative to the wall in the wall plane. With replicas every value is computed per replica, the table gives the mean and, after
+-, the standard error of the mean from the replica scatter (sd / sqrt(n)).

Prints markdown: one table per case and wall, then the pooled (K, mu) pairs per wall kind with a
least-squares line mu = a + b K and the correlation coefficient.
"""

import math
import os
import sys

import numpy as np

from dem_files import read_fields, read_walls


def read_case(path):
    """The few keys needed, from the campaign's flat case.toml (section.key = number)."""
    out, section = {}, ""
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if not line:
                continue
            if line.startswith("["):
                section = line.strip("[]")
                continue
            if "=" in line:
                k, v = (x.strip() for x in line.split("=", 1))
                try:
                    out[f"{section}.{k}"] = float(v)
                except ValueError:
                    out[f"{section}.{k}"] = v.strip('"')
    rb = 0.5 * out["geometry.barrel_diameter"]
    rs = 0.5 * out["geometry.shaft_diameter"]
    if "geometry.pitch" in out:
        pitch = out["geometry.pitch"]
    else:
        pitch = out["geometry.pitch_ratio"] * out["geometry.barrel_diameter"]
    return dict(rb=rb, rs=rs, pitch=pitch, t=out.get("geometry.flight_thickness", 0.0),
                omega=out["operation.speed_rad_s"], name=out.get(".name", os.path.basename(os.path.dirname(path))),
                mu={w: out.get(f"friction.{w}", 0.0) for w in ("barrel", "shaft", "flight")})


COMP = ("rr", "tt", "zz", "rt", "rz", "tz")


def tensor(cells, idx):
    """Volume-weighted mean stress tensor (3 x 3, basis r, theta, z) of the cells idx."""
    w = cells["volume_m3"][idx]
    s = {c: np.sum(cells[f"sigma_{c}_pa"][idx] * w) / np.sum(w) for c in COMP}
    return np.array([[s["rr"], s["rt"], s["rz"]],
                     [s["rt"], s["tt"], s["tz"]],
                     [s["rz"], s["tz"], s["zz"]]])


def mean_velocity(cells, idx):
    m = cells["mass_kg"][idx]
    if np.sum(m) <= 0:
        return np.zeros(3)
    return np.array([np.sum(cells[k][idx] * m) / np.sum(m)
                     for k in ("v_r_m_s", "v_theta_m_s", "v_z_m_s")])


def wall_ratios(S, n, u):
    """K, K_perp, K_mean, |sigma_ns|/sigma_nn and the slip angle for stress S (compression > 0),
    unit wall normal n and relative velocity u (all in the local basis r, theta, z)."""
    n = n / np.linalg.norm(n)
    us = u - np.dot(u, n) * n
    if np.linalg.norm(us) == 0:
        return None
    s = us / np.linalg.norm(us)
    p = np.cross(n, s)
    snn = n @ S @ n
    return dict(K=(s @ S @ s) / snn, Kp=(p @ S @ p) / snn,
                Km=0.5 * ((s @ S @ s) + (p @ S @ p)) / snn,
                bulk=abs(n @ S @ s) / snn, snn=snn, s=s, slip=np.linalg.norm(us))


def analyse_run(d, case, depth=1, cells=1):
    """Per wall, a list of band dicts for one run directory d; the map cells depth ... depth +
    cells - 1 from the wall (1: the one next to it) pooled."""
    f = read_fields(d)
    if "sigma_rr_pa" not in f:
        sys.exit(f"{d}/fields.csv has no stress tensor columns (a run of an older screwflow)")
    w = read_walls(d)
    rb, rs, pitch, omega = case["rb"], case["rs"], case["pitch"], case["omega"]
    h = pitch / (2 * math.pi)
    r_vals = np.unique(np.round(f["r_m"], 12))
    z_vals = np.unique(np.round(f["zeta_m"], 12))
    nr, nz = len(r_vals), len(z_vals)
    ir = np.searchsorted(r_vals, np.round(f["r_m"], 12))
    iz = np.searchsorted(z_vals, np.round(f["zeta_m"], 12))
    out = {}
    # Barrel and shaft: bands of zeta.
    layers = range(depth - 1, depth - 1 + cells)
    for side, rings in (("barrel", [nr - 1 - k for k in layers]), ("shaft", list(layers))):
        m = w["surface"] == side
        P, T = w["pressure_pa"][m], w["shear_pa"][m]
        nw = len(P)
        nb = 8
        bands = []
        for b in range(nb):
            wsel = slice(b * nw // nb, (b + 1) * nw // nb)
            zsel = range(b * nz // nb, (b + 1) * nz // nb)
            idx = np.where(np.isin(ir, rings) & np.isin(iz, list(zsel)))[0]
            S = tensor(f, idx)
            v = mean_velocity(f, idx)
            if side == "shaft":
                v[1] -= omega * rs
            q = wall_ratios(S, np.array([1.0, 0.0, 0.0]), v)
            mu = np.sum(T[wsel]) / np.sum(P[wsel]) if np.sum(P[wsel]) > 0 else float("nan")
            bands.append(dict(label=f"{b / nb:.3f}-{(b + 1) / nb:.3f}", mu=mu,
                              pn=np.mean(P[wsel]), **(q or {})))
        out[side] = bands
    # Flights: radial bins.
    for side, cols in (("trailing", [nz - 1 - k for k in layers]), ("leading", list(layers))):
        m = w["surface"] == side
        P, T, c = w["pressure_pa"][m], w["shear_pa"][m], w["coordinate_m"][m]
        bands = []
        for k in range(len(P)):
            idx = np.where((ir == k) & np.isin(iz, cols))[0]
            r = r_vals[k]
            S = tensor(f, idx)
            v = mean_velocity(f, idx)
            v[1] -= omega * r
            n = np.array([0.0, h / r, 1.0])
            q = wall_ratios(S, n, v)
            mu = T[k] / P[k] if P[k] > 0 else float("nan")
            bands.append(dict(label=f"{(c[k] - rs) * 1e3:.2f}", mu=mu, pn=P[k], **(q or {})))
        out[side] = bands
    return out


def replica_dirs(d):
    reps = sorted(x for x in os.listdir(d) if x.startswith("replica_"))
    return [os.path.join(d, x) for x in reps] if reps else [d]


def mean_se(values):
    v = np.array([x for x in values if np.isfinite(x)])
    if len(v) == 0:
        return float("nan"), float("nan")
    if len(v) < 2:
        return v.mean(), float("nan")
    return v.mean(), v.std(ddof=1) / math.sqrt(len(v))


def fmt(m, s, n=3):
    if not np.isfinite(m):
        return "-"
    return f"{m:.{n}f}" if not np.isfinite(s) else f"{m:.{n}f} +- {s:.{n}f}"


KEYS = ("mu", "K", "Kp", "Km", "bulk", "slip")


def main(dirs, depth=1, cells=1):
    pooled = {}
    for d in dirs:
        case = read_case(os.path.join(d, "case.toml"))
        runs = [analyse_run(x, case, depth, cells) for x in replica_dirs(d)]
        pb = np.mean([np.mean([b["pn"] for b in r["barrel"]]) for r in runs])
        print(f"## {case['name']} ({len(runs)} replica(s); wall friction barrel {case['mu']['barrel']}, "
              f"shaft {case['mu']['shaft']}, flight {case['mu']['flight']})")
        print()
        for side in ("barrel", "shaft", "trailing", "leading"):
            coord = "band zeta/p" if side in ("barrel", "shaft") else "r - r_s (mm)"
            wall_mu = case["mu"]["flight" if side in ("trailing", "leading") else side]
            print(f"{side} (contact friction {wall_mu}):")
            print()
            print(f"| {coord} | P_n / mean barrel P_n | map sigma_nn / P_n | mobilised mu | K = s_ss/s_nn | "
                  "K_perp | K_mean | bulk abs(s_ns)/s_nn | slip speed / (omega r_b) | "
                  "slip dir (theta, z) or (r, helix) |")
            print("|---|---|---|---|---|---|---|---|---|---|")
            for b in range(len(runs[0][side])):
                rows = [r[side][b] for r in runs]
                vals = {k: mean_se([x.get(k, float("nan")) for x in rows]) for k in KEYS}
                vals["slip"] = tuple(v / (case["omega"] * case["rb"]) for v in vals["slip"])
                pn = np.mean([x["pn"] for x in rows])
                snn = np.mean([x.get("snn", float("nan")) for x in rows])
                s = rows[0].get("s")
                sdir = "-" if s is None else (f"({s[1]:+.2f}, {s[2]:+.2f})" if side in ("barrel", "shaft")
                                              else f"({s[0]:+.2f}, {np.hypot(s[1], s[2]):.2f})")
                print(f"| {rows[0]['label']} | {pn / pb:.3f} | {snn / pn if pn > 0 else float('nan'):.2f} | "
                      + " | ".join(fmt(*vals[k]) for k in KEYS) + f" | {sdir} |")
                if wall_mu > 0 and np.isfinite(vals["mu"][0]) and np.isfinite(vals["K"][0]) and pn > 0.02 * pb:
                    kind = "flight" if side in ("trailing", "leading") else side
                    pooled.setdefault((kind, wall_mu), []).append(
                        (case["name"], side, rows[0]["label"], vals["K"][0], vals["Kp"][0], vals["Km"][0],
                         vals["mu"][0], pn / pb, vals["slip"][0]))
            print()
    print("## Pooled: mobilised friction against K (bands with P_n > 0.02 mean barrel P_n)")
    print()
    print("| wall (contact friction) | bands | K range | mu range | mu = a + b K: a, b | r(mu, K) | "
          "r(mu, K_perp) | r(mu, K_mean) | r(mu, P_n) | r(mu, slip speed) | rms residual | "
          "mu = a + b K + c slip: a, b, c | its rms |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    allp = []
    for (kind, wmu), rows in sorted(pooled.items()):
        allp += rows
        print(line_fit(f"{kind} ({wmu})", rows))
    print(line_fit("all walls", allp))
    print()


def line_fit(name, rows):
    K = np.array([r[3] for r in rows])
    Kp = np.array([r[4] for r in rows])
    Km = np.array([r[5] for r in rows])
    mu = np.array([r[6] for r in rows])
    pn = np.array([r[7] for r in rows])
    slip = np.array([r[8] for r in rows])
    if len(rows) < 3:
        return f"| {name} | {len(rows)} | | | | | | | | | | | |"
    b, a = np.polyfit(K, mu, 1)
    res = mu - (a + b * K)
    corr = lambda x: np.corrcoef(x, mu)[0, 1]
    return (f"| {name} | {len(rows)} | {K.min():.2f} - {K.max():.2f} | {mu.min():.3f} - {mu.max():.3f} | "
            f"{a:.3f}, {b:+.3f} | {corr(K):+.2f} | {corr(Kp):+.2f} | {corr(Km):+.2f} | "
            f"{corr(pn):+.2f} | {corr(slip):+.2f} | "
            f"{np.sqrt(np.mean(res * res)):.3f} | " + two_variable(K, slip, mu))


def two_variable(K, slip, mu):
    """Least squares mu = a + b K + c slip and its rms residual, as table cells."""
    if len(mu) < 4:
        return " | |"
    A = np.column_stack([np.ones_like(K), K, slip])
    coef, *_ = np.linalg.lstsq(A, mu, rcond=None)
    res = mu - A @ coef
    return f"{coef[0]:.3f}, {coef[1]:+.3f}, {coef[2]:+.3f} | {np.sqrt(np.mean(res * res)):.3f} |"


if __name__ == "__main__":
    args = sys.argv[1:]
    opts = {"depth": 1, "cells": 1}
    while args and args[0].startswith("--"):
        key, _, value = args.pop(0)[2:].partition("=")
        if key not in opts or not value.isdigit() or int(value) < 1:
            sys.exit(__doc__)
        opts[key] = int(value)
    if not args:
        sys.exit(__doc__)
    main(args, opts["depth"], opts["cells"])
