#!/usr/bin/env python3
"""Which way the DEM's wall friction points, against the sheared model's walls.

    /usr/bin/python3 validation/sheared/wall_friction/table.py [SCREWFLOW] > validation/sheared/wall_friction/table.md

For every case run by run.sh beside this script (summary.json of a `screwflow dem` run of the campaign's
case) and every wall, over the wall's total normal force:
  along   the friction's component against the particle centres' motion over the wall (the DEM's
          mobilised_friction, docs/physics.md "DEM measurements"),
  |f_t|   the friction's magnitude (friction_magnitude),
  axial   the axial (e_z) component of the friction on the particles (friction_axial); negative holds
          the conveying back,
  a_along the axial component of the part against the motion (friction_axial_along_motion): what the
          axial component would be if the friction opposed the centres' motion, as a Coulomb wall does,
and the sheared model's |t| / P_n and axial component of the same wall (`solve --set
model.kinematics=sheared --json`, `walls`; its friction opposes the material's slip, so along = |f_t|
and axial = a_along there). Measures only; it judges nothing.
"""
import glob
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.dirname(HERE))
from dem_files import read_summary, solve  # noqa: E402

SURFACES = ("barrel", "shaft", "leading", "trailing")


def model_walls(exe, name):
    case = os.path.join(TOP, "validation", "campaign", name, "case.toml")
    return solve(exe, case, ["--set", "model.kinematics=sheared"])["walls"]


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "screwflow"
    names = sorted((os.path.basename(os.path.dirname(f))
                    for f in glob.glob(os.path.join(HERE, "pd*_mu*", "summary.json"))),
                   key=lambda n: (int(n[2]), n))
    print("command: validation/sheared/wall_friction/table.py " + exe)
    print()
    print("Per wall, over its normal force: DEM along / |f_t| / axial / a_along; model |t| / P_n, axial.")
    print()
    print("| case | V_a/(omega r_b) | " + " | ".join(SURFACES) + " |")
    print("|---|---|" + "---|" * len(SURFACES))
    for name in names:
        s = read_summary(os.path.join(HERE, name))
        m = model_walls(exe, name)
        cells = []
        for w in SURFACES:
            if s["friction"]["barrel" if w == "barrel" else ("shaft" if w == "shaft" else "flight")] == 0:
                cells.append("frictionless")
                continue
            cells.append(f"{s['mobilised_friction'][w]:.3f} / {s['friction_magnitude'][w]:.3f} / "
                         f"{s['friction_axial'][w]:+.3f} / {s['friction_axial_along_motion'][w]:+.3f}; "
                         f"{m[w]['mobilised_friction']:.3f}, {m[w]['axial_friction']:+.3f}")
        print(f"| {name} | {s['scaled_axial_velocity']:.4f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
