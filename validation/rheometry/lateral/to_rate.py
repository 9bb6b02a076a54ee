#!/usr/bin/env python3
"""The slip limit against the wall layer's in-plane strain rate along the slip, for cases/rheology.toml.

Each group below is a set of wall cells whose period Lx (the slip direction) strained at one constant
rate: the rate cap of the lateral barostat held the whole average (an imposed K the bulk never
carries: 10 or 3 compresses, 0.1 or 0.5 extends), or no control at all (rate 0). Per cell:
    E = D_xx d_p / v_layer,   D_xx = d ln Lx / dt = ln(L_end / L_start) / t_average,
t_average = average_strain / (V / H) (average_strain = 2, the protocol's), v_layer the mean x velocity
of the particles touching the wall (the wall layer's slip); compression negative. Replicas are
combined per nominal I as in table.py, then the two I with equal weights.

usage: to_rate.py [PREFIX]   (run in validation/rheometry/lateral; prints a table and the arrays)
"""
import csv
import math
import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from table import emean, point  # noqa: E402

AVERAGE_STRAIN = 2.0
D_P = 1e-3  # m, the campaign's mean diameter

# (label rate in V/H, [(directory, lateral, imposed K or None)])
GROUPS = [
    (-0.2, [("kappa150_slip_cap0.2", "slip", 3.0)]),
    (-0.1, [("kappa150_slip_cap0.1", "slip", 3.0)]),
    (-0.05, [("kappa150_slip", "slip", 3.0)]),  # K = 2 is held on the 0.3 wall (not at the cap)
    (-0.02, [("kappa150_slip_rate0.02", "slip", 10.0)]),
    (0.0, [("kappa150_slip", "none", None), ("natural_check_kappa150", "none", None)]),
    (0.02, [("kappa150_slip_rate0.02", "slip", 0.1)]),
    (0.05, [("kappa150_slip", "slip", 0.5)]),
    (0.1, [("kappa150_slip_cap0.1", "slip", 0.5)]),
    (0.2, [("kappa150_slip_cap0.2", "slip", 0.5)]),
]


def cells(d, lateral, k):
    try:
        rows = list(csv.DictReader(open(d + "/points.csv")))
    except FileNotFoundError:
        return []
    out = []
    for r in rows:
        if r["kind"] != "wall" or r["status"] != "completed" or r["lateral"] != lateral:
            continue
        if k is not None and float(r["lateral_ratio_target"]) != k:
            continue
        rate = float(r["lateral_strain"]) / AVERAGE_STRAIN * float(r["shear_rate_s"])
        r = dict(r)
        r["E"] = rate * D_P / float(r["slip_velocity_m_s"])
        r["E_se"] = 0.0
        r["rate_over_VH"] = float(r["lateral_strain"]) / AVERAGE_STRAIN
        r["rate_over_VH_se"] = 0.0
        r["speed"] = float(r["slip_velocity_m_s"]) / float(r["top_velocity_m_s"])
        r["speed_se"] = 0.0
        out.append(r)
    return out


def main():
    prefix = sys.argv[1] if len(sys.argv) > 1 else "strain_rate"
    walls = {}
    print("| wall friction | rate d ln Lx/dt / (V/H) | E = D_xx d_p / v_layer | K | slip limit | "
          "wall-layer speed / V | cells |\n|---|---|---|---|---|---|---|")
    for label, members in GROUPS:
        rows = sum((cells(*m) for m in members), [])
        for fr in sorted({float(r["wall_friction"]) for r in rows}, reverse=True):
            sel = [r for r in rows if float(r["wall_friction"]) == fr]
            by_i = {}
            for r in sel:
                by_i.setdefault(float(r["I_target"]), []).append(r)
            agg = {}
            for key in ("mu", "E", "slip_ratio", "rate_over_VH", "speed"):
                agg[key] = emean([point(rs, key, key + "_se") for rs in by_i.values()])
            walls.setdefault(fr, []).append((label, agg, len(sel)))
            print(f"| {fr:g} | {agg['rate_over_VH'][0]:+.3f} | {agg['E'][0]:+.4f} +- "
                  f"{agg['E'][1]:.4f} | {agg['slip_ratio'][0]:.2f} | {agg['mu'][0]:.3f} +- "
                  f"{agg['mu'][1]:.3f} | {agg['speed'][0]:.2f} | {len(sel)} |")
    for fr, pts in walls.items():
        pts.sort(key=lambda p: p[1]["E"][0])
        f = lambda v: ", ".join(f"{x:.4f}" for x in v)  # noqa: E731
        print(f"\n# friction {fr:g}: rate / (V/H) of each point: "
              + ", ".join(f"{p[0]:+g}" for p in pts))
        print(f"{prefix} = [{f(p[1]['E'][0] for p in pts)}]")
        print(f"{prefix}_se = [{f(p[1]['E'][1] for p in pts)}]")
        print(f"{prefix}_slip_limit = [{f(p[1]['mu'][0] for p in pts)}]")
        print(f"{prefix}_slip_limit_se = [{f(p[1]['mu'][1] for p in pts)}]")


if __name__ == "__main__":
    main()
