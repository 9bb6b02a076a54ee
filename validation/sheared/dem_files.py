"""Readers of the result files the validation/sheared scripts compare, written once for all of them.

A `screwflow dem CASE --out DIR` run (or one replica_<k>/ of a --replicas set) holds
  DIR/summary.json   the run's means (scaled_axial_velocity and its _stderr, phi_b_deg,
                     mean_barrel_pressure_pa, ...),
  DIR/profiles.csv   the radial bins' velocities,
  DIR/walls.csv      the wall bins (surface, coordinate_m, pressure_pa, shear_pa, ...),
  DIR/fields.csv     the (r, zeta) map (r_m, zeta_m, volume_m3, velocities, stresses);
and `screwflow solve CASE --out-fields F.csv` writes the model's nodal fields in the same CSV form;
stiffness_n_m() reads a case's contact stiffness and solve() runs `screwflow solve --json`.
Imported by the scripts beside it (they run with this directory first on sys.path). Needs numpy.
"""
import json
import math
import os
import subprocess
import tomllib

import numpy as np


def read_csv(path):
    """The columns of a CSV file with a header line: {name: numpy array}, float where every value
    is a number, else strings."""
    with open(path) as f:
        head = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    cols = {}
    for k, name in enumerate(head):
        vals = [r[k] for r in rows]
        try:
            cols[name] = np.array([float(v) for v in vals])
        except ValueError:
            cols[name] = np.array(vals)
    return cols


def summary_path(d):
    return os.path.join(d, "summary.json")


def read_summary(d):
    """DIR/summary.json as a dict."""
    with open(summary_path(d)) as f:
        return json.load(f)


def read_profiles(d):
    """DIR/profiles.csv by column."""
    return read_csv(os.path.join(d, "profiles.csv"))


def read_walls(d):
    """DIR/walls.csv by column."""
    return read_csv(os.path.join(d, "walls.csv"))


def fields_path(d):
    return os.path.join(d, "fields.csv")


def read_fields(d):
    """DIR/fields.csv by column."""
    return read_csv(fields_path(d))


def stiffness_n_m(case_toml):
    """(k_n in N/m, d_p in m) of a DEM case: [dem] normal_stiffness_mg_over_d times m g / d_p, m the
    mass of a sphere of the mean diameter d_p ([dem] particle_diameter) at [material]
    particle_density, g = 9.81 m/s^2 (the case's default gravity)."""
    with open(case_toml, "rb") as f:
        c = tomllib.load(f)
    dp = c["dem"]["particle_diameter"]
    mass = c["material"]["particle_density"] * math.pi * dp ** 3 / 6
    return c["dem"]["normal_stiffness_mg_over_d"] * mass * 9.81 / dp, dp


def solve(exe, case, sets):
    """`exe solve case *sets --json` as a dict; exits with the command and its stderr if it printed
    nothing."""
    cmd = [exe, "solve", case, *sets, "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if not p.stdout.strip():
        raise SystemExit(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    return json.loads(p.stdout)
