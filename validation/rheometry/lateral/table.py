#!/usr/bin/env python3
"""The lateral-stress table of the wall cells from points.csv files (screwflow rheometry
--wall-lateral-ratios): per wall friction and imposed K, the measured K = sigma_xx / sigma_wall,
K_perp = sigma_zz / sigma_wall, the slip limit (wall shear / wall normal stress), the wall-layer
speed / V and ln(L_end / L_start) of the controlled period over the average.

A point (one nominal I) combines its replicas as screwflow does: the mean, and the larger of the
replica scatter s / sqrt(n) and the runs' block errors combined sqrt(sum se^2) / n. The row of an
imposed K is the equal-weight mean of its points (nominal I; see emean). The sets' own
rheology.toml files (written by screwflow) use inverse-variance weights instead.

usage: table.py DIR [DIR ...]   (prints a Markdown table per directory)
"""
import csv
import math
import sys


def point(rows, key, key_se):
    n = len(rows)
    v = [float(r[key]) for r in rows]
    m = sum(v) / n
    se = math.sqrt(sum(float(r[key_se]) ** 2 for r in rows)) / n
    if n >= 2:
        s2 = sum((x - m) ** 2 for x in v) / (n - 1)
        se = max(se, math.sqrt(s2 / n))
    return m, se


def wmean(vals):
    """Inverse-variance mean and its standard error (the flat calibration's rule)."""
    if any(se <= 0 for _, se in vals):
        return sum(v for v, _ in vals) / len(vals), 0.0
    w = sum(1 / se**2 for _, se in vals)
    return sum(v / se**2 for v, se in vals) / w, 1 / math.sqrt(w)


def emean(vals):
    """Equal-weight mean and its standard error sqrt(sum se^2) / n: used over the nominal I,
    because a cell whose wall layer locks (it slides at the contact friction without
    fluctuating) has a block error near 0 and would take all the inverse-variance weight."""
    n = len(vals)
    return sum(v for v, _ in vals) / n, math.sqrt(sum(se**2 for _, se in vals)) / n


def table(d):
    rows = [r for r in csv.DictReader(open(d + "/points.csv")) if r["kind"] == "wall"
            and r["status"] == "completed"]
    out = []
    for fr in sorted({float(r["wall_friction"]) for r in rows}, reverse=True):
        sel = [r for r in rows if float(r["wall_friction"]) == fr]
        series = sorted({(r["lateral"], float(r["lateral_ratio_target"])) for r in sel},
                        key=lambda s: (s[0] != "none", s[1]))
        for lat, k in series:
            ser = [r for r in sel if r["lateral"] == lat and float(r["lateral_ratio_target"]) == k]
            pts = {}
            for r in ser:
                pts.setdefault(float(r["I_target"]), []).append(r)
            mu, kx, kz, sp, ls, reps = [], [], [], [], [], 0
            for i, rs in sorted(pts.items()):
                mu.append(point(rs, "mu", "mu_se"))
                kx.append(point(rs, "slip_ratio", "slip_ratio_se"))
                kz.append(point(rs, "transverse_ratio", "transverse_ratio_se"))
                sp.append(sum(float(r["slip_velocity_m_s"]) / float(r["top_velocity_m_s"])
                              for r in rs) / len(rs))
                ls.append(sum(float(r["lateral_strain"]) for r in rs) / len(rs))
                reps += len(rs)
            m, mse = emean(mu)
            a, ase = emean(kx)
            b, bse = emean(kz)
            per_i = ", ".join(f"{x[0]:.3f}" for x in mu)
            out.append(f"| {fr:g} | {lat} | {k:g} | {a:.3f} +- {ase:.3f} | {b:.3f} +- {bse:.3f} | "
                       f"{m:.3f} +- {mse:.3f} | {per_i} | {sum(sp) / len(sp):.2f} | "
                       f"{max(ls, key=abs):+.3f} | {reps} |")
    head = ("| wall friction | control | K imposed | K = sigma_xx / sigma_wall | "
            "K_perp = sigma_zz / sigma_wall | slip limit | per nominal I (0.03, 0.01) | "
            "wall-layer speed / V | ln L change | cells |\n|---|---|---|---|---|---|---|---|---|---|")
    return head + "\n" + "\n".join(out)


if __name__ == "__main__":
    for d in sys.argv[1:]:
        print(f"\n{d}\n")
        print(table(d))
