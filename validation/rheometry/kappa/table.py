#!/usr/bin/env python3
"""Bulk friction, solid fraction and flat-wall slip limits of the campaign particles (k_n = 1e4 m g / d_p)
against the stiffness number kappa = k_n / (P d_p) of the cell, from the rheometry directories in this folder
and the kappa = 1000 calibration in ../bulk and ../walls. Prints a Markdown table.

Usage (from the repository root):  validation/rheometry/kappa/table.py
"""
import csv
import math
import pathlib
import statistics
import tomllib

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent

# kappa -> (directory of the simple-shear points, directory of the wall cells)
SETS = {
    150: (HERE / "k150_bulk", HERE / "k150_walls"),
    400: (HERE / "k400", HERE / "k400"),
    1000: (ROOT / "bulk", ROOT / "walls"),
    3000: (HERE / "k3000", HERE / "k3000"),
}
INERTIAL_NUMBERS = ("0.003", "0.01", "0.03")


def bulk_point(directory, target):
    """Mean mu and phi over the replicas at one nominal I, with the standard error of the mean: the larger
    of the replica scatter / sqrt(n) and the runs' own block errors combined."""
    rows = [r for r in csv.DictReader(open(directory / "points.csv"))
            if r["kind"] == "bulk" and r["status"] == "completed"
            and math.isclose(float(r["I_target"]), float(target)) and int(r["particles"]) >= 500]
    if not rows:
        return None
    out = []
    for key in ("mu", "phi"):
        values = [float(r[key]) for r in rows]
        blocks = [float(r[key + "_se"]) for r in rows]
        scatter = statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else 0.0
        own = math.sqrt(sum(b * b for b in blocks)) / len(blocks)
        out.append((statistics.mean(values), max(scatter, own), len(values)))
    return out


def wall_limits(directory):
    """Slip limit and its standard error per wall friction, from the directory's rheology.toml."""
    data = tomllib.load(open(directory / "rheology.toml", "rb"))
    limits = {}
    for wall in data.get("wall", {}).values():
        if wall.get("simulated"):
            limits[wall["friction"]] = (wall["slip_limit"], wall["slip_limit_se"])
    pressure = data["protocol"].get("wall_pressure_pa", data["protocol"]["pressure_pa"])
    return limits, pressure


def main():
    print("| kappa | P (Pa) | mu at I = " + " / ".join(INERTIAL_NUMBERS) +
          " | phi at I = " + " / ".join(INERTIAL_NUMBERS) + " | slip limit, 0.5 wall | 0.3 wall |")
    print("|---|---|---|---|---|---|")
    for kappa, (bulk_dir, wall_dir) in SETS.items():
        points = [bulk_point(bulk_dir, target) for target in INERTIAL_NUMBERS]
        mu = " / ".join(f"{p[0][0]:.3f} +- {p[0][1]:.3f}" if p else "-" for p in points)
        phi = " / ".join(f"{p[1][0]:.4f} +- {p[1][1]:.4f}" if p else "-" for p in points)
        limits, pressure = wall_limits(wall_dir)
        walls = " | ".join(f"{limits[f][0]:.3f} +- {limits[f][1]:.3f}" if f in limits else "-"
                           for f in (0.5, 0.3))
        print(f"| {kappa} | {pressure:.1f} | {mu} | {phi} | {walls} |")


if __name__ == "__main__":
    main()
