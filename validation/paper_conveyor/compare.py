#!/usr/bin/python3
"""The paper-size conveyor (D_b = 38 d_p, D_s = 13 d_p): what each DEM run cost, what it measured, and how it
compares with the reduced conveyor's DEM (D_b = 16 d_p, D_s = 5.5 d_p) and with the models.

  /usr/bin/python3 validation/paper_conveyor/compare.py SCREWFLOW

prints Markdown on stdout (pasted into validation/paper_conveyor/README.md).

DEM data: validation/paper_conveyor/k<k_n>/<case>[/seed2] (made by run_series.sh; a dataset counts when its
summary.json says "completed"). The DEM value is the mean over the replicas; its standard error is, with two
replicas, the larger of |a - b| / 2 (the replica scatter) and the combined block standard error
sqrt(se_a^2 + se_b^2) / 2, labelled "replicas"; with one replica, the run's block standard error alone,
labelled "block" (the campaign found it to understate the scatter between packings by a factor of about 1.7).

The reduced conveyor's DEM at the same case and stiffness: k_n = 1e4 is the campaign
(validation/campaign/<case>, replica validation/campaign/seed2/<case>); 1e5 and 1e6 are the stiffness series
(validation/stiffness/k1e5/<case>[/seed2], k1e6/...), which holds screw friction 0.5 only. Its value and
standard error are formed the same way. The difference is paper - reduced with the combined standard error
sqrt(se_paper^2 + se_reduced^2); the pre-registered size rule (README.md) calls the conveyor size an effect
when |difference| > 2 combined standard errors.

Models, each solved from the dataset's own case.toml:
  - the rigid plug: `SCREWFLOW solve CASE --json` (the case's closure "isotropic", contact friction);
  - the sheared-flow model: `SCREWFLOW solve CASE --set model.kinematics=sheared --json`, its bulk rheology
    looked up in cases/rheology.toml by the [dem] particles (campaign-k1e4, -k1e5, -k1e6).

Cost: particles and steps from summary.json, wall seconds and peak resident memory (max_rss_kb, from
/usr/bin/time -f %M) from run.txt, particle-steps/s as the run measured it (summary.json
particle_steps_per_second); bytes/particle = peak RSS / particles (the executable's fixed few MB included).
Mean pressure P = summary.json mean_pressure_pa; kappa = k_n / (P d_p), k_n in N/m = [dem]
normal_stiffness_mg_over_d times m g / d_p (m the mass of a sphere of diameter d_p at the particle density,
g = 9.81 m/s^2).
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(TOP, "validation", "sheared"))
import dem_files  # noqa: E402  (the readers of summary.json, profiles.csv, walls.csv, fields.csv)

# The paper's set (k_n = 1e5: p/d 1 - 5 at screw friction 0 and 0.5; 1e6: p/d 1 and 3), and the size
# question's runs at the campaign's stiffness 1e4.
GROUPS = (
    ("1e4", [f"pd{p}_mu0.5" for p in (3, 5)]),
    ("1e5", [f"pd{p}_mu{m}" for p in (1, 2, 3, 4, 5) for m in ("0.5", "0")]),
    ("1e6", [f"pd{p}_mu{m}" for p in (1, 3) for m in ("0.5", "0")]),
)
WALLS = ("barrel", "shaft", "leading", "trailing")


def completed(d):
    if not os.path.exists(dem_files.summary_path(d)):
        return None
    s = dem_files.read_summary(d)
    return s if s.get("status") == "completed" else None


def replicas(dirs):
    return [(d, s) for d in dirs for s in [completed(d)] if s is not None]


def paper_dirs(k, name):
    base = os.path.join(HERE, f"k{k}", name)
    return [base, os.path.join(base, "seed2")]


def reduced_dirs(k, name):
    if k == "1e4":
        c = os.path.join(TOP, "validation", "campaign")
        return [os.path.join(c, name), os.path.join(c, "seed2", name)]
    base = os.path.join(TOP, "validation", "stiffness", f"k{k}", name)
    return [base, os.path.join(base, "seed2")]


def va_stats(reps):
    """(mean, se, label) of V_a/(omega r_b) over the replicas (see the module's docstring)."""
    va = [s["scaled_axial_velocity"] for _, s in reps]
    se = [s["scaled_axial_velocity_stderr"] for _, s in reps]
    mean = sum(va) / len(va)
    if len(va) == 2:
        return mean, max(abs(va[0] - va[1]) / 2, math.hypot(se[0], se[1]) / 2), "replicas"
    return mean, se[0], "block"


def run_txt(d):
    """run.txt as {key: value}."""
    out = {}
    p = os.path.join(d, "run.txt")
    if os.path.exists(p):
        with open(p) as f:
            for line in f:
                if ": " in line:
                    key, val = line.rstrip("\n").split(": ", 1)
                    out[key] = val
    return out


def model_text(r):
    v = r["scaled_axial_velocity"]
    return f"{v:.4f}" if r["status"] == "converged" else f"{r['status']} ({v:.4f})"


def fmt_rss(kb, particles):
    try:
        kb = int(kb)
    except (TypeError, ValueError):
        return "?", "?"
    return f"{kb / 1024:.0f}", f"{kb * 1024 / particles:.0f}"


def rigid_plug_at(pd, phi_deg):
    """V_a/(omega r_b) of a rigid plug at plug angle phi_b: tan a tan phi / (tan a + tan phi), tan a = (p/d)/pi
    (the same as validation/stiffness/compare.py)."""
    ta = pd / math.pi
    tp = math.tan(math.radians(phi_deg))
    return ta * tp / (ta + tp)


def state(reps):
    """(phi_b, mobilised friction text, P, kappa) averaged over the replicas."""
    phi = sum(s["phi_b_deg"] for _, s in reps) / len(reps)
    mob = "/".join(f"{sum(s['mobilised_friction'][w] for _, s in reps) / len(reps):.2f}" for w in WALLS)
    pressure = sum(s["mean_pressure_pa"] for _, s in reps) / len(reps)
    kn, dp = dem_files.stiffness_n_m(os.path.join(reps[0][0], "case.toml"))
    return phi, mob, pressure, kn / (pressure * dp)


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: compare.py SCREWFLOW")
    exe = sys.argv[1]
    print("Printed by `/usr/bin/python3 validation/paper_conveyor/compare.py SCREWFLOW` (see its header). "
          "Per run: particles, steps, wall s (run.txt), particle-steps/s (as the run measured it), peak RSS "
          "(MB, /usr/bin/time) and RSS per particle. DEM V_a/(ω r_b) ± se: \"replicas\" = two seeds, "
          "\"block\" = one run's block standard error (understates the scatter between packings). "
          "Mobilised friction per wall barrel/shaft/leading/trailing flight face; P the mean pressure; "
          "κ = k_n/(P d_p). Reduced = the 16 d_p conveyor's DEM at the same case and stiffness; Δ = paper − "
          "reduced ± combined se, and |Δ| in combined se. Models from the dataset's own case.toml.")
    sizes = []
    for k, names in GROUPS:
        rows = []
        missing = []
        for name in names:
            reps = replicas(paper_dirs(k, name))
            if not reps:
                missing.append(name)
                continue
            rows.append((name, reps))
        print()
        print(f"### k_n = {k} m g / d_p")
        print()
        if not rows:
            print("No completed dataset. Not run: " + ", ".join(missing) + ".")
            continue
        print("| case | seeds | particles | steps | wall s | particle-steps/s | peak RSS MB | bytes/particle | "
              "DEM V_a/(ω r_b) ± se | φ_b ° | mobilised μ b/s/l/t | P (Pa) | κ | reduced DEM ± se | "
              "Δ paper − reduced | \\|Δ\\|/se | rigid plug | sheared | sheared − DEM |")
        print("|" + "---|" * 19)
        for name, reps in rows:
            mean, err, label = va_stats(reps)
            costs = []
            for d, s in reps:
                rt = run_txt(d)
                mb, bpp = fmt_rss(rt.get("max_rss_kb"), s["particles"])
                costs.append((s["particles"], s["steps"], rt.get("wall_seconds", "?"),
                              f"{s['particle_steps_per_second']:.2e}", mb, bpp))
            cost_cols = [" / ".join(str(c[i]) for c in costs) if len({c[i] for c in costs}) > 1
                         else str(costs[0][i]) for i in range(6)]
            phi, mob, pressure, kappa = state(reps)
            red = replicas(reduced_dirs(k, name))
            if red:
                rm, re, rl = va_stats(red)
                comb = math.hypot(err, re)
                diff = mean - rm
                red_txt = f"{rm:.4f} ± {re:.4f} ({rl})"
                d_txt = f"{diff:+.4f} ± {comb:.4f} ({100 * diff / rm:+.1f} %)"
                n_txt = f"{abs(diff) / comb:.1f}"
                sizes.append((k, name, mean, err, label, len(reps), rm, re, rl, len(red), diff, comb,
                              state(reps), state(red)))
            else:
                red_txt, d_txt, n_txt = "none", "", ""
            case = os.path.join(reps[0][0], "case.toml")
            rigid = dem_files.solve(exe, case, [])
            sheared = dem_files.solve(exe, case, ["--set", "model.kinematics=sheared"])
            sv = sheared["scaled_axial_velocity"]
            seeds = ", ".join("2" if d.endswith("seed2") else "1" for d, _ in reps)
            print(f"| {name} | {seeds} | " + " | ".join(cost_cols) +
                  f" | {mean:.4f} ± {err:.4f} ({label}) | {phi:.1f} | {mob} | {pressure:.0f} | "
                  f"{kappa:.0f} | {red_txt} | {d_txt} | {n_txt} | {model_text(rigid)} | "
                  f"{model_text(sheared)} | {100 * (sv - mean) / mean:+.1f} % |")
        if missing:
            print()
            print("Not run (no completed summary.json): " + ", ".join(missing) + ".")
    print()
    print("### The size rule (pre-registered in README.md): k_n = 1e4, screw friction 0.5, "
          "|V_a(38 d_p) − V_a(16 d_p)| > 2 combined se?")
    print()
    rule = [r for r in sizes if r[0] == "1e4"]
    if not rule:
        print("Not decided: no completed k_n = 1e4 paper-conveyor dataset.")
    for k, name, m, e, lab, n, rm, re, rl, rn, diff, comb, _, _ in rule:
        verdict = "differs (size effect)" if abs(diff) > 2 * comb else "no difference beyond 2 se"
        print(f"- {name}: paper {m:.4f} ± {e:.4f} ({n} seed{'s' if n > 1 else ''}, {lab} se), reduced "
              f"{rm:.4f} ± {re:.4f} ({rn} seeds, {rl} se); Δ = {diff:+.4f} ± {comb:.4f} "
              f"({100 * diff / rm:+.1f} %, {abs(diff) / comb:.1f} se): **{verdict}**"
              + ("" if n > 1 else "; one paper seed, so its se is the block se, which understates the "
                 "scatter between packings"))

    if sizes:
        print()
        print("What differs between the sizes (paper / reduced, each over its replicas): the plug angle φ_b, the "
              "DEM's V_a over a rigid plug's at the DEM's own φ_b (rigid_plug_at; 1 = rigid kinematics), the "
              "friction mobilised per wall, the mean pressure P and κ = k_n/(P d_p).")
        print()
        print("| k_n | case | V_a paper / reduced | φ_b ° | V_a / rigid plug at φ_b | mobilised μ b/s/l/t | "
              "P (Pa) | κ |")
        print("|---|---|---|---|---|---|---|---|")
        for k, name, m, e, lab, n, rm, re, rl, rn, diff, comb, sp, sr in sizes:
            pd = float(name[2:name.index("_")])
            print(f"| {k} | {name} | {m:.4f} / {rm:.4f} | {sp[0]:.1f} / {sr[0]:.1f} | "
                  f"{m / rigid_plug_at(pd, sp[0]):.3f} / {rm / rigid_plug_at(pd, sr[0]):.3f} | "
                  f"{sp[1]} / {sr[1]} | {sp[2]:.0f} / {sr[2]:.0f} | {sp[3]:.0f} / {sr[3]:.0f} |")


if __name__ == "__main__":
    main()
