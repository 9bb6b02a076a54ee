#!/usr/bin/python3
"""The stiffness series: DEM V_a / (omega r_b) at k_n = 1e4, 1e5, 1e6 m g / d_p against the models.

  /usr/bin/python3 validation/stiffness/compare.py SCREWFLOW > validation/stiffness/README.md

DEM data: k_n = 1e4 is the campaign (validation/campaign/pd<p>_mu0.5, replica validation/campaign/seed2/);
1e5 and 1e6 are validation/stiffness/k1e5/pd<p>_mu0.5[/seed2] and k1e6/... (made by run_series.sh). A
stiffness whose datasets are missing is listed as missing. The DEM value is the mean over the replicas; its
standard error is, with two replicas, the larger of |a - b| / 2 (the replica scatter) and the combined block
standard error sqrt(se_a^2 + se_b^2) / 2; with one replica, the block standard error alone (which the
campaign found to understate the scatter between packings by a factor of about 1.7).

Models, each solved from the stiffness's own case.toml (the campaign's case with [dem]
normal_stiffness_mg_over_d changed, nothing else):
  - the rigid plug: `SCREWFLOW solve CASE --json` (default kinematics, the case's closure "isotropic",
    contact friction);
  - the sheared-flow model: `SCREWFLOW solve CASE --set model.kinematics=sheared --json`, whose bulk rheology
    is looked up in the rheology table by the [dem] particles, so each stiffness takes its own entry
    (campaign-k1e4, -k1e5, -k1e6); the entry used is printed.
The rule pre-registered for the campaign (max(5 %, 2 standard errors)) is applied to the sheared model.
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(TOP, "validation", "sheared"))
import dem_files  # noqa: E402  (the readers of the DEM's result files)
PDS = (1, 3, 5)
STIFF = ("1e4", "1e5", "1e6")


def dataset_dirs(k, pd):
    name = f"pd{pd}_mu0.5"
    if k == "1e4":
        c = os.path.join(TOP, "validation", "campaign")
        return [os.path.join(c, name), os.path.join(c, "seed2", name)]
    base = os.path.join(HERE, f"k{k}", name)
    return [base, os.path.join(base, "seed2")]


def load_dem(k, pd):
    reps = []
    for d in dataset_dirs(k, pd):
        if os.path.exists(dem_files.summary_path(d)):
            s = dem_files.read_summary(d)
            if s.get("status") == "completed":
                reps.append((d, s))
    return reps


def dem_stats(reps):
    va = [s["scaled_axial_velocity"] for _, s in reps]
    se = [s["scaled_axial_velocity_stderr"] for _, s in reps]
    phi = [s["phi_b_deg"] for _, s in reps]
    mob = {k: sum(s["mobilised_friction"][k] for _, s in reps) / len(reps)
           for k in ("barrel", "shaft", "leading", "trailing")}
    mean = sum(va) / len(va)
    if len(va) == 2:
        err = max(abs(va[0] - va[1]) / 2, math.sqrt(se[0] ** 2 + se[1] ** 2) / 2)
    else:
        err = se[0]
    return mean, err, va, sum(phi) / len(phi), mob


def rigid_plug_at(pd, phi_deg):
    """V_a/(omega r_b) of a rigid plug at plug angle phi_b: tan a tan phi / (tan a + tan phi), tan a = (p/d)/pi."""
    ta = pd / math.pi
    tp = math.tan(math.radians(phi_deg))
    return ta * tp / (ta + tp)


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: compare.py SCREWFLOW")
    exe = sys.argv[1]
    rows = []
    missing = []
    for k in STIFF:
        for pd in PDS:
            reps = load_dem(k, pd)
            if not reps:
                missing.append(f"k{k}/pd{pd}_mu0.5")
                continue
            case = os.path.join(reps[0][0], "case.toml")
            rigid = dem_files.solve(exe, case, [])
            sheared = dem_files.solve(exe, case, ["--set", "model.kinematics=sheared"])
            rows.append((k, pd, reps, dem_stats(reps), rigid, sheared))

    print("# The stiffness series: screw friction 0.5, zero gravity, k_n = 1e4, 1e5, 1e6 m g / d_p")
    print()
    print("Everything above the hand-written conclusion is printed by `/usr/bin/python3 "
          "validation/stiffness/compare.py build/screwflow` (the DEM runs by `validation/stiffness/run_series.sh build/screwflow`; "
          "see the header of both scripts).")
    print()
    print("The campaign's reduced conveyor (D_b = 16 d_p, D_s = 5.5 d_p, fill 0.56, omega = 20 rad/s, barrel, "
          "particle and screw friction 0.5, no gravity) at p/d = 1, 3, 5 with the normal stiffness raised from the "
          "campaign's 1e4 m g / d_p to 1e5 and 1e6; k_t = 2/7 k_n, the paper's restitution 0.4855 (gamma_n grows "
          "as sqrt(k_n)), dt = t_c / 10, 1 start-up and 2 averaged turns as in the campaign. 1e4: the campaign "
          "(seeds 1 and 2); 1e5: seeds 1 and 2; 1e6: seeds 1 and 2.")
    print()
    print("| k_n (m g/d_p) | p/d | replicas V_a/(ω r_b) | DEM mean ± se | DEM φ_b ° | rigid plug at DEM φ_b "
          "(DEM/plug) | DEM mobilised μ barrel/shaft/leading/trailing | rigid plug (default) | sheared | "
          "sheared − DEM | rule max(5 %, 2 se) | sheared φ_b ° | rheology entry |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for k, pd, reps, (mean, err, va, phi, mob), rigid, sheared in rows:
        reps_s = ", ".join(f"{v:.4f}" for v in va)
        plug = rigid_plug_at(pd, phi)
        rv = rigid["scaled_axial_velocity"]
        rtxt = f"{rv:.4f}" if rigid["status"] == "converged" else f"{rigid['status']} ({rv:.4f})"
        sv = sheared["scaled_axial_velocity"]
        ok = sheared["status"] == "converged" and abs(sv - mean) <= max(0.05 * mean, 2 * err)
        entry = str(sheared.get("rheology", {}).get("source", "")).split(":")[-1].strip()
        mobs = "/".join(f"{mob[w]:.2f}" for w in ("barrel", "shaft", "leading", "trailing"))
        print(f"| {k} | {pd} | {reps_s} | {mean:.4f} ± {err:.4f} | {phi:.1f} | {plug:.4f} ({mean / plug:.2f}) | "
              f"{mobs} | {rtxt} | {sv:.4f} | {100 * (sv - mean) / mean:+.1f} % | {'pass' if ok else 'FAIL'} | "
              f"{sheared['phi_b_deg']:.1f} | {entry} |")
    if missing:
        print()
        print("Not run (no completed summary.json): " + ", ".join(missing) + ".")
    print()
    print("DEM change with stiffness, relative to k_n = 1e4 (difference ± combined se):")
    print()
    base = {pd: st for k, pd, _, st, _, _ in rows if k == "1e4"}
    for k, pd, _, (mean, err, _, _, _), _, sheared in rows:
        if k == "1e4" or pd not in base:
            continue
        m0, e0 = base[pd][0], base[pd][1]
        print(f"- p/d = {pd}, k_n = {k}: DEM {100 * (mean - m0) / m0:+.1f} % "
              f"± {100 * math.hypot(err, e0) / m0:.1f} %")
    print()
    print("The DEM's mean pressure (summary.json mean_pressure_pa, over the replicas) and the stiffness number "
          "kappa = k_n / (P d_p) it gives, k_n in N/m and d_p from the dataset's case.toml (stiffness_n_m):")
    print()
    print("| k_n (m g/d_p) | p/d | mean pressure P (Pa) | kappa = k_n / (P d_p) |")
    print("|---|---|---|---|")
    for k, pd, reps, _, _, _ in rows:
        pressure = sum(s["mean_pressure_pa"] for _, s in reps) / len(reps)
        kn, dp = dem_files.stiffness_n_m(os.path.join(reps[0][0], "case.toml"))
        print(f"| {k} | {pd} | {pressure:.0f} | {kn / (pressure * dp):.0f} |")
    print()
    print("Sheared model parameters by entry (quasi-static: the case gives no pressure in Pa, so only mu_s acts):")
    print()
    seen = set()
    for k, pd, _, _, _, sheared in rows:
        r = sheared.get("rheology", {})
        entry = str(r.get("source", "")).split(":")[-1].strip()
        if entry in seen:
            continue
        seen.add(entry)
        print(f"- {entry}: mu_s {r.get('mu_s')}, mu_2 {r.get('mu_2')}, I_0 {r.get('I_0')}, "
              f"pressure scale {r.get('pressure_scale_pa')} Pa")


if __name__ == "__main__":
    main()
