#!/usr/bin/env python3
"""What each wall carries, the DEM campaign against the sheared model, every zero-gravity case.

    /usr/bin/python3 validation/sheared/wall_loads.py [SCREWFLOW] > validation/sheared/wall_loads.md

Per case and wall (barrel, shaft, leading and trailing flight): the mean normal stress over the
wall's area relative to the barrel's, and the mobilised friction: for the DEM its summary's
mobilised_friction, the friction projected on the particle centres' motion over the wall; for the
model its |t| / P_n (its friction opposes the material's slip). The DEM's friction is larger than
that projection where its wall grains roll and spin: validation/sheared/wall_friction/ has its
magnitude and axial components. The DEM's come from walls.csv and summary.json of validation/campaign/<case> and
validation/campaign/seed2/<case> (the mean of the two replicas; wall_means of
validation/fill_size/table.py: barrel and shaft bins equal in zeta, flight bins weighted by the
helicoid's area element), the model's from `SCREWFLOW solve CASE --set model.kinematics=sheared
--json` (its `walls`, the same definitions). Measures only; it judges nothing. Needs numpy.
"""
import glob
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(TOP, "validation", "fill_size"))
from dem_files import read_summary, solve  # noqa: E402
from table import SURFACES, lead_m, wall_means  # noqa: E402

CAMPAIGN = os.path.join(TOP, "validation", "campaign")


def dem_loads(name):
    """{surface: (P / P_barrel, mobilised friction)}, the mean over the campaign's replicas."""
    dirs = [d for d in (os.path.join(CAMPAIGN, name), os.path.join(CAMPAIGN, "seed2", name))
            if os.path.exists(os.path.join(d, "summary.json"))]
    h = lead_m(os.path.join(dirs[0], "case.toml"))
    out = {}
    for s in SURFACES:
        ratio = [wall_means(d, h)[s] / wall_means(d, h)["barrel"] for d in dirs]
        mu = [read_summary(d)["mobilised_friction"][s] for d in dirs]
        out[s] = (float(np.mean(ratio)), float(np.mean(mu)))
    return out, len(dirs)


def model_loads(exe, name):
    j = solve(exe, os.path.join(CAMPAIGN, name, "case.toml"), ["--set", "model.kinematics=sheared"])
    w = j["walls"]
    return {s: (w[s]["mean_normal_stress"], w[s]["mobilised_friction"]) for s in SURFACES}, j["status"]


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "screwflow"
    cases = sorted((os.path.basename(d) for d in glob.glob(os.path.join(CAMPAIGN, "pd*_mu*"))
                    if "gravity" not in d), key=lambda n: (int(n[2]), n))
    print("command: validation/sheared/wall_loads.py " + exe)
    print()
    print("Per wall: mean normal stress / the barrel's, then mobilised friction (DEM: along the particle "
          "centres' motion; model: |t| / P_n); DEM (replica mean), model.")
    print()
    print("| case | runs | " + " | ".join(f"{s} P/P_b: DEM, model" for s in SURFACES[1:]) + " | "
          + " | ".join(f"{s} mu: DEM, model" for s in SURFACES) + " | model status |")
    print("|---|---|" + "---|" * (2 * len(SURFACES) - 1) + "---|")
    for name in cases:
        dem, runs = dem_loads(name)
        model, status = model_loads(exe, name)
        ratios = " | ".join(f"{dem[s][0]:.3f}, {model[s][0]:.3f}" for s in SURFACES[1:])
        mus = " | ".join(f"{dem[s][1]:.3f}, {model[s][1]:.3f}" for s in SURFACES)
        print(f"| {name} | {runs} | {ratios} | {mus} | {status} |")


if __name__ == "__main__":
    main()
