#!/usr/bin/python3
"""The radial v_theta rule of the sheared-flow model against the DEM campaign.

  /usr/bin/python3 validation/sheared/vtheta_rule.py SCREWFLOW > validation/sheared/vtheta_rule.md

The rule (the issue's "radial profile of v_theta within 0.03 omega r_b, judged against the DEM's maps and
replica standard errors", made exact in validation/campaign/datasets.toml before this script was first run):
at every zero-gravity campaign case (pd1 ... pd5, screw friction 0, 0.3, 0.5), solved as
validate/compare_campaign.py solve it (`solve CASE/case.toml --set model.kinematics=sheared`, nothing else),
the model's lab-frame v_theta averaged over each of the DEM's radial bins (volume weighted over the bin and
over zeta, diagnose_profiles.Field.bin_mean) must lie within max(0.03, 2 se) omega r_b of the DEM's bin value
in every bin, the DEM's value being the mean of its two replicas (validation/campaign/CASE and seed2/CASE) and
se = |seed2 - seed1| / 2 its standard error. Printed per case: the largest |model - DEM| and its bin, the
number of failing bins, and the largest difference without the two bins next to the barrel (for
information only: the rule counts every bin; the centres of the first grain layer at the barrel, 0.45 - 0.55 d_p
from it, lie in the second bin). Needs numpy.
"""
import math
import os
import sys
import tempfile

from diagnose_profiles import Field, run_model
from dem_files import read_profiles

HERE = os.path.dirname(os.path.abspath(__file__))
CAMPAIGN = os.path.join(HERE, "..", "campaign")
TOLERANCE = 0.03  # omega r_b


def judge(exe, name, tmp):
    d = os.path.join(CAMPAIGN, name)
    m, fields = run_model(exe, d, tmp)
    g = m["case"]["geometry"]
    rb, rs = g["barrel_diameter_m"] / 2, g["shaft_diameter_m"] / 2
    omega = m["case"]["operation"]["speed_rad_s"]
    fr = m["case"]["friction"]
    mu = {"barrel": fr["barrel"], "shaft": fr["shaft"], "leading": fr["flight"],
          "trailing": fr["flight"]}
    F = Field(fields, rb, g["pitch_m"], m["rheology"]["mu_s"], mu)
    F.set_scale(omega)
    p1 = read_profiles(d)
    p2 = read_profiles(os.path.join(CAMPAIGN, "seed2", name))
    vs = omega * rb
    r = p1["r_m"]
    width = r[1] - r[0]
    rows = []
    for k in range(len(r)):
        model = F.bin_mean((r[k] - 0.5 * width) / rb, (r[k] + 0.5 * width) / rb)[0]
        a, b = p1["v_theta_m_s"][k] / vs, p2["v_theta_m_s"][k] / vs
        dem, se = 0.5 * (a + b), 0.5 * abs(b - a)
        allow = max(TOLERANCE, 2 * se)
        rows.append(((r[k] - rs) / 1e-3, model - dem, allow))
    return m["status"], rows


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    exe = sys.argv[1]
    print("command: /usr/bin/python3 validation/sheared/vtheta_rule.py " + exe)
    print()
    print("| case | model status | largest abs(model - DEM) (omega r_b) | at r - r_s (d_p) | allowance there | "
          "failing bins | largest without the two barrel bins | rule |")
    print("|---|---|---|---|---|---|---|---|")
    passed = 0
    cases = [f"pd{p}_mu{mu}" for p in range(1, 6) for mu in ("0", "0.3", "0.5")]
    with tempfile.TemporaryDirectory() as tmp:
        for name in cases:
            status, rows = judge(exe, name, tmp)
            worst = max(rows, key=lambda x: abs(x[1]))
            inner = max(abs(x[1]) for x in rows[:-2])
            failing = sum(1 for _, diff, allow in rows if abs(diff) > allow)
            ok = status == "converged" and failing == 0
            passed += ok
            print(f"| {name} | {status} | {worst[1]:+.4f} | {worst[0]:.2f} | {worst[2]:.3f} | "
                  f"{failing} of {len(rows)} | {inner:.4f} | {'pass' if ok else 'FAIL'} |")
    print()
    print(f"rule: {passed} of {len(cases)} pass")


if __name__ == "__main__":
    main()
