#!/usr/bin/env python3
"""The wall-layer curves for cases/rheology.toml from a lateral series' points.csv.

For each wall friction: the controlled rows (one per imposed K) with their MEASURED ratio (K =
sigma_xx / sigma_wall for a slip series, K_perp = sigma_zz / sigma_wall for a transverse one) and
slip limit, combined as in table.py (replicas, then equal weights over the nominal I). Rows
whose period moved at the barostat's rate cap over the whole average (|ln L change| >= 0.09 of
the cap's 0.10) are the same state whatever K was imposed (the bulk creeping under the capped
compression or extension), so those of one sign are merged into one point (inverse-variance means
of the ratio and the slip limit). The points are then sorted by ratio; neighbours closer than
0.05 in ratio are merged the same way so that the ratios increase strictly.

usage: to_rheology.py DIR slip|transverse PREFIX   (prints the arrays, one wall friction each)
"""
import math
import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from table import emean, point, wmean  # noqa: E402
import csv  # noqa: E402


def curves(d, direction):
    rows = [r for r in csv.DictReader(open(d + "/points.csv"))
            if r["kind"] == "wall" and r["status"] == "completed" and r["lateral"] == direction]
    key = "slip_ratio" if direction == "slip" else "transverse_ratio"
    out = {}
    for fr in sorted({float(r["wall_friction"]) for r in rows}, reverse=True):
        pts = []
        for k in sorted({float(r["lateral_ratio_target"]) for r in rows}):
            ser = [r for r in rows if float(r["wall_friction"]) == fr
                   and float(r["lateral_ratio_target"]) == k]
            by_i = {}
            for r in ser:
                by_i.setdefault(float(r["I_target"]), []).append(r)
            mu = [point(rs, "mu", "mu_se") for rs in by_i.values()]
            kk = [point(rs, key, key + "_se") for rs in by_i.values()]
            ls = [sum(float(r["lateral_strain"]) for r in rs) / len(rs) for rs in by_i.values()]
            capped = 0
            if all(x >= 0.09 for x in ls):
                capped = 1
            elif all(x <= -0.09 for x in ls):
                capped = -1
            pts.append((emean(kk), emean(mu), capped, [k]))

        def merge(group):
            kv = wmean([p[0] for p in group])
            mv = wmean([p[1] for p in group])
            return (kv, mv, group[0][2], sum((p[3] for p in group), []))

        merged = [p for p in pts if p[2] == 0]
        for sign in (-1, 1):
            g = [p for p in pts if p[2] == sign]
            if g:
                merged.append(merge(g))
        merged.sort(key=lambda p: p[0][0])
        final = []
        for p in merged:
            if final and p[0][0] - final[-1][0][0] < 0.05:
                final[-1] = merge([final[-1], p])
            else:
                final.append(p)
        out[fr] = final
    return out


def main():
    d, direction, prefix = sys.argv[1], sys.argv[2], sys.argv[3]
    for fr, pts in curves(d, direction).items():
        f = lambda v: ", ".join(f"{x:.3f}" for x in v)  # noqa: E731
        print(f"# friction {fr:g}; imposed K of each point: "
              + "; ".join("/".join(f"{k:g}" for k in p[3]) + (" (at the cap)" if p[2] else "")
                          for p in pts))
        print(f"{prefix}ratio = [{f(p[0][0] for p in pts)}]")
        print(f"{prefix}ratio_se = [{f(p[0][1] for p in pts)}]")
        print(f"{prefix}slip_limit = [{f(p[1][0] for p in pts)}]")
        print(f"{prefix}slip_limit_se = [{f(p[1][1] for p in pts)}]")


if __name__ == "__main__":
    main()
