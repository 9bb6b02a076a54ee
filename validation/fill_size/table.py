#!/usr/bin/env python3
"""The DEM at p/d 3, screw friction 0.5, zero gravity, against the filled channel's stiffness number.

    /usr/bin/python3 validation/fill_size/table.py

Reads the committed summary.json and case.toml of every p/d 3, friction 0.5 DEM dataset that varies
one of stiffness, conveyor size or fill from the campaign's case (validation/campaign/pd3_mu0.5 and its
seed2/, validation/stiffness/k1e5 and k1e6, validation/paper_conveyor/k1e4, validation/fill_size) and
prints them sorted by kappa = k_n / (P d_p), P the run's mean pressure, k_n in N/m from the case
(normal_stiffness_mg_over_d times m g / d_p, m the mass of a d_p sphere, g = 9.81 m/s^2). Replicas
(seed2/) are averaged, with the standard error of the mean from their scatter; a single run shows its
block standard error. A second table gives, per wall, the mean normal stress over the wall's area
relative to the barrel's (walls.csv: barrel and shaft bins equal in zeta, flight bins weighted by the
helicoid's area element sqrt(r^2 + h^2) dr, h = p / (2 pi)) and the mobilised friction of summary.json
(the wall's shear along the material's motion over its normal force). Measures only; it judges nothing.
Needs numpy.
"""
import math
import os
import sys
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(TOP, "validation", "sheared"))
from dem_files import read_summary, read_walls, stiffness_n_m  # noqa: E402

SURFACES = ("barrel", "shaft", "leading", "trailing")

# (label, what differs from the campaign, its replicas' directories relative to validation/)
SETS = [
    ("campaign", "-", ["campaign/pd3_mu0.5", "campaign/seed2/pd3_mu0.5"]),
    ("stiffness k_n 1e5", "k_n x 10", ["stiffness/k1e5/pd3_mu0.5", "stiffness/k1e5/pd3_mu0.5/seed2"]),
    ("stiffness k_n 1e6", "k_n x 100", ["stiffness/k1e6/pd3_mu0.5", "stiffness/k1e6/pd3_mu0.5/seed2"]),
    ("size D_b 24 d_p", "D_b, D_s x 1.5", ["fill_size/d24/pd3_mu0.5"]),
    ("size D_b 38 d_p", "D_b, D_s x 2.375",
     ["paper_conveyor/k1e4/pd3_mu0.5", "paper_conveyor/k1e4/pd3_mu0.5/seed2"]),
    ("fill 0.53", "fill 0.56 -> 0.53", ["fill_size/fill0.53/pd3_mu0.5"]),
    ("fill 0.50", "fill 0.56 -> 0.50", ["fill_size/fill0.50/pd3_mu0.5"]),
]


def lead_m(case_path):
    """The screw's lead h = p / (2 pi) in m, from the case's geometry (pitch or pitch_ratio)."""
    with open(case_path, "rb") as f:
        g = tomllib.load(f)["geometry"]
    pitch = g["pitch"] if "pitch" in g else g["pitch_ratio"] * g["barrel_diameter"]
    return pitch / (2 * math.pi)


def wall_means(d, h):
    """{surface: mean normal stress (Pa) over the wall's area} of one run."""
    w = read_walls(d)
    out = {}
    for surface in SURFACES:
        on = w["surface"] == surface
        weight = np.ones(on.sum()) if surface in ("barrel", "shaft") else np.hypot(w["coordinate_m"][on], h)
        out[surface] = float(np.sum(weight * w["pressure_pa"][on]) / np.sum(weight))
    return out


def wall_table(sets):
    """Per dataset and wall: normal stress / barrel normal stress and mobilised friction, replica means."""
    print("| kappa | dataset | V_a/(omega r_b) | " + " | ".join(f"{s}: P/P_barrel, mu" for s in SURFACES) + " |")
    print("|---|---|---|" + "---|" * len(SURFACES))
    for kappa, label, dirs, va in sorted(sets):
        h = lead_m(os.path.join(dirs[0], "case.toml"))
        ratios = {s: [] for s in SURFACES}
        mus = {s: [] for s in SURFACES}
        for d in dirs:
            means = wall_means(d, h)
            mobilised = read_summary(d)["mobilised_friction"]
            for s in SURFACES:
                ratios[s].append(means[s] / means["barrel"])
                mus[s].append(mobilised[s])
        cells = " | ".join(f"{np.mean(ratios[s]):.3f}, {np.mean(mus[s]):.3f}" for s in SURFACES)
        print(f"| {kappa:.0f} | {label} | {va:.4f} | {cells} |")


def main():
    rows = []
    walls = []
    for label, change, rels in SETS:
        dirs = [os.path.join(TOP, "validation", r) for r in rels]
        s = [read_summary(d) for d in dirs]
        va = np.array([x["scaled_axial_velocity"] for x in s])
        se = va.std(ddof=1) / math.sqrt(len(va)) if len(va) > 1 else s[0]["scaled_axial_velocity_stderr"]
        kn, dp = stiffness_n_m(os.path.join(dirs[0], "case.toml"))
        p = np.mean([x["mean_pressure_pa"] for x in s])
        phi = np.mean([x["phi_b_deg"] for x in s])
        rows.append((kn / (p * dp), label, change, len(va), va.mean(), se, phi, p, s[0]["particles"]))
        walls.append((kn / (p * dp), label, dirs, va.mean()))
    print("| kappa = k_n/(P d_p) | dataset | differs from the campaign by | runs | V_a/(omega r_b) +- se |"
          " phi_b deg | mean P (Pa) | particles |")
    print("|---|---|---|---|---|---|---|---|")
    for k, label, change, n, va, se, phi, p, parts in sorted(rows):
        kind = "replicas" if n > 1 else "block"
        print(f"| {k:.0f} | {label} | {change} | {n} | {va:.4f} +- {se:.4f} ({kind}) | {phi:.1f} | {p:.0f} "
              f"| {parts} |")
    print()
    wall_table(walls)


if __name__ == "__main__":
    main()
