#!/usr/bin/env python3
"""Does the DEM's core flow below the bulk's yield? The stress ratio and the inertial number of the
(r, zeta) map cells away from every wall, against the simple-shear rheology of the same particles.

    /usr/bin/python3 validation/sheared/core_stress_ratio.py [SET ...]

SET is a `screwflow dem CASE --replicas N` directory with the stress maps (default: the three sets of
validation/sheared/dem_stress/). Per replica and map cell, from fields.csv (lab-frame velocities and
the stress tensor in the local cylindrical basis, compression positive):
  sigma the stress, P = tr(sigma) / 3, s = sigma - P 1, mu_loc = sqrt(s : s / 2) / P,
  D the strain rate of the helically symmetric velocity field (d/dtheta = -h d/dzeta,
  d/dz = -d/dzeta, h = p / (2 pi), central differences on the map's grid),
  |gdot| = sqrt(2 D_dev : D_dev), I = |gdot| d_p / sqrt(P / rho_p),
  c = (-s : D_dev) / (|s| |D_dev|), the alignment of the shear stress with the shear (1: coaxial),
mu_loc = sqrt(s : s / 2) / P is the stress ratio of the sheared model's law (|tau| = mu(I) P with
|tau| = sqrt(tau : tau / 2), P = tr(sigma) / 3), which takes the simple-shear cell's fitted mu(I) for
it; the cell itself measures tau_xy / sigma_yy with I from sigma_yy, which equals mu_loc only
without normal-stress differences (the cell's full stress tensor is not recorded, so the two are
not compared here). This script measures; it judges nothing (no rule). The core is every
cell more than `--wall-cells` cells (default 2, one grain of the half-grain bins) from the barrel,
the shaft and both flights. Printed per set: the core's volume-weighted mean of mu_loc, I and c with
their standard errors over the replicas (sd / sqrt(N)), the I that random errors of the size of the
velocities' standard errors alone give (the noise floor of the differences), the 10 and 90 %
quantiles of mu_loc over the core cells, and the rheometry's mu(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I) at the core's mean I
(cases/rheology.toml, the entry whose stiffness matches the set's case.toml). Needs numpy.
"""
import argparse
import math
import os
import sys
import tomllib

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dem_files import read_fields  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", ".."))


def grid(f, name, rs, zs):
    g = np.zeros((len(rs), len(zs)))
    i = np.searchsorted(rs, f["r_m"])
    j = np.searchsorted(zs, f["zeta_m"])
    g[i, j] = f[name]
    return g


def strain_rate(vr, vt, vz, rs, zs, lead):
    """D (r, zeta grid x 3 x 3, cylindrical basis) of a helically symmetric lab-frame velocity
    field."""
    r = rs[:, None] * np.ones((1, len(zs)))

    def d_r(g):
        return np.gradient(g, rs, axis=0)

    def d_z(g):
        return np.gradient(g, zs, axis=1)

    hr = lead / r
    D = np.zeros((len(rs), len(zs), 3, 3))
    D[..., 0, 0] = d_r(vr)
    D[..., 1, 1] = -hr * d_z(vt) + vr / r
    D[..., 2, 2] = -d_z(vz)
    D[..., 0, 1] = D[..., 1, 0] = 0.5 * (d_r(vt) - vt / r - hr * d_z(vr))
    D[..., 0, 2] = D[..., 2, 0] = 0.5 * (-d_z(vr) + d_r(vz))
    D[..., 1, 2] = D[..., 2, 1] = 0.5 * (-hr * d_z(vz) - d_z(vt))
    return D


def deviator(t):
    return t - (np.trace(t, axis1=2, axis2=3) / 3.0)[..., None, None] * np.eye(3)


def cell_measures(f, lead, dp, rho, draws=20):
    """mu_loc, I, alignment, cell volume and the noise floor of I on the (r, zeta) grid of one
    fields.csv. The noise floor: the mean over `draws` fields of independent normal errors with each
    cell's velocity standard errors (fixed seed) of the I that such an error field alone gives."""
    rs, zs = np.unique(f["r_m"]), np.unique(f["zeta_m"])
    vel = [grid(f, k, rs, zs) for k in ("v_r_m_s", "v_theta_m_s", "v_z_m_s")]
    se = [grid(f, k, rs, zs) for k in ("v_r_se_m_s", "v_theta_se_m_s", "v_z_se_m_s")]
    S = np.zeros((len(rs), len(zs), 3, 3))
    pairs = {"rr": (0, 0), "tt": (1, 1), "zz": (2, 2), "rt": (0, 1), "rz": (0, 2), "tz": (1, 2)}
    for k, (a, b) in pairs.items():
        S[..., a, b] = S[..., b, a] = grid(f, "sigma_" + k + "_pa", rs, zs)
    P = np.trace(S, axis1=2, axis2=3) / 3.0
    s = deviator(S)
    Dd = deviator(strain_rate(*vel, rs, zs, lead))
    ss = np.einsum("...ij,...ij", s, s)
    dd = np.einsum("...ij,...ij", Dd, Dd)
    mu = np.sqrt(0.5 * ss) / P
    scale = dp / np.sqrt(P / rho)
    inertial = np.sqrt(2.0 * dd) * scale
    align = np.einsum("...ij,...ij", -s, Dd) / np.sqrt(ss * dd + 1e-300)
    rng = np.random.default_rng(1)
    floor = np.zeros_like(P)
    for _ in range(draws):
        noise = [rng.normal(0.0, 1.0, e.shape) * e for e in se]
        Dn = deviator(strain_rate(*noise, rs, zs, lead))
        floor += np.sqrt(2.0 * np.einsum("...ij,...ij", Dn, Dn)) * scale / draws
    vol = grid(f, "volume_m3", rs, zs)
    return mu, inertial, align, vol, floor


def rheology_entry(case):
    with open(os.path.join(TOP, "cases", "rheology.toml"), "rb") as fh:
        table = tomllib.load(fh)
    k = case["dem"].get("normal_stiffness_mg_over_d")
    for e in table["particles"]:
        if math.isclose(e["key"]["normal_stiffness_mg_over_d"], k, rel_tol=1e-4):
            return e
    sys.exit(f"no rheology entry at normal_stiffness_mg_over_d = {k}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sets", nargs="*")
    ap.add_argument("--wall-cells", type=int, default=2)
    a = ap.parse_args()
    names = ("pd3_mu0", "pd3_mu0.5", "pd5_mu0.5")
    sets = a.sets or [os.path.join(HERE, "dem_stress", n) for n in names]
    print("| set | replicas | core mu_loc | 10 - 90 % of cells | core I | I of the sampling noise |"
          " alignment c | rheometry mu(I) at core I | mu_s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for d in sets:
        with open(os.path.join(d, "case.toml"), "rb") as fh:
            case = tomllib.load(fh)
        g = case["geometry"]
        lead = g["pitch_ratio"] * g["barrel_diameter"] / (2 * math.pi)
        dp = case["dem"]["particle_diameter"]
        rho = case["material"]["particle_density"]
        reps = sorted(x for x in os.listdir(d) if x.startswith("replica_"))
        w = a.wall_cells
        per, cells, floor = [], [], []
        for rep in reps:
            f = read_fields(os.path.join(d, rep))
            mu, inertial, align, vol, noise = cell_measures(f, lead, dp, rho)
            core = (slice(w, mu.shape[0] - w), slice(w, mu.shape[1] - w))
            v = vol[core]
            per.append([np.sum(x[core] * v) / np.sum(v) for x in (mu, inertial, align)])
            cells.extend(mu[core].ravel())
            floor.append(np.sum(noise[core] * v) / np.sum(v))
        per = np.array(per)
        mean = per.mean(axis=0)
        se = per.std(axis=0, ddof=1) / math.sqrt(len(per)) if len(per) > 1 else np.full(3, float("nan"))
        b = rheology_entry(case)["bulk"]
        mu_i = b["mu_s"] + (b["mu_2"] - b["mu_s"]) / (1.0 + b["I_0"] / mean[1])
        q10, q90 = np.quantile(cells, [0.1, 0.9])
        print(f"| {os.path.relpath(d, TOP)} | {len(per)} | {mean[0]:.3f} +- {se[0]:.3f} "
              f"| {q10:.2f} - {q90:.2f} | {mean[1]:.4f} +- {se[1]:.4f} | {np.mean(floor):.4f} "
              f"| {mean[2]:.3f} +- {se[2]:.3f} "
              f"| {mu_i:.3f} | {b['mu_s']:.4f} |")


if __name__ == "__main__":
    main()
