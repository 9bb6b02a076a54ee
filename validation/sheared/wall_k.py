#!/usr/bin/python3
"""The sheared model's own lateral stress ratio K along its walls, for the zero-gravity campaign cases.

  /usr/bin/python3 validation/sheared/wall_k.py SCREWFLOW [--set key=value ...] [CASE ...]

CASE names are directories of validation/campaign (default: every zero-gravity case). For each it runs
`SCREWFLOW solve CASE/case.toml --set model.kinematics=sheared [--set ...] --json --out-fields F.csv`
(F in a temporary directory), rebuilds the field with validation/sheared/diagnose_profiles.py's Field
(the model's Q2/Q1 interpolation and quasi-static pointwise law), and evaluates at the wall points
(docs/sheared.md section 3; sigma = P I - tau, compressive positive):

  sigma_nn = P - n.tau.n (its smooth positive part), s = v_slip / sqrt(|v_slip|^2 + delta^2),
  K = (P - s.tau.s) / sigma_nn,  p = n x s,  K_perp = (P - p.tau.p) / sigma_nn,
  K_mean = (K + K_perp) / 2,  E = (s.D.s) d_p / sqrt(|v_slip|^2 + delta^2) (the in-plane strain rate
  along the slip over the slip speed, D the strain rate, compression negative),
  mu_w = the wall law's friction (contact, or the layer law's smooth_min(mu_c, f(K)) with
  model.wall_law = "layer", smooth_min(mu_c, f(E)) with "layer-rate"),

in the bands of validation/sheared/wall_stress_ratio.py (the DEM's): barrel and shaft in 8 bands of zeta
from the leading flight (zeta = 0) to the trailing, pushing one (zeta = p); the flights in 10 radial bins
of the gap. Each band value is normal-force weighted (P_n-weighted), P_n in units of the mean barrel
normal stress. The rebuilt barrel torque is printed beside solve's torque_per_pressure_m3: they must
agree (the check that the rebuilt law is the one solve used).
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import diagnose_profiles as dp  # noqa: E402

CAMPAIGN = os.path.join(HERE, "..", "campaign")
K_WIDTH = 0.05    # sheared::Options::wall_ratio_width
MIN_WIDTH = 0.01  # sheared::Options::wall_min_width


def soft_plus(x, w):
    return 0.5 * (x + math.sqrt(x * x + w * w))


def curve_value(curve, k):
    ks, fs = curve
    out = fs[0]
    for i in range(len(ks) - 1):
        m = (fs[i + 1] - fs[i]) / (ks[i + 1] - ks[i])
        out += m * (soft_plus(k - ks[i], K_WIDTH) - soft_plus(k - ks[i + 1], K_WIDTH))
    return out


def wall_point(F, side, r, zeta, mu_c, curve):
    """P_n, K, K_perp, mu_w, friction magnitude and slip speed at a wall point (scaled)."""
    q = F.q(r, zeta)
    _, c, s, _, _ = F.helix(r)
    n = {"shaft": np.array([-1.0, 0, 0]), "barrel": np.array([1.0, 0, 0]),
         "leading": np.array([0, s, c]), "trailing": np.array([0, -s, -c])}[side]
    t, _ = F.tau(q, r)
    pn = q[9] - n @ t @ n
    pn_pos = 0.5 * (pn + math.sqrt(pn * pn + dp.PFLOOR ** 2))
    v = F.cyl(q, r)
    if side == "barrel":
        v[1] += 1.0
    e = v / math.sqrt(v @ v + dp.DELTA ** 2)
    p = np.cross(n, e)
    k = (q[9] - e @ t @ e) / pn_pos
    kp = (q[9] - p @ t @ p) / pn_pos
    E = F.dp * (e @ velocity_gradient(F, q, r) @ e) / math.sqrt(v @ v + dp.DELTA ** 2)
    mu = mu_c
    if curve is not None and mu_c > 0:
        x = E if curve[2] == "E" else k
        mu = mu_c - soft_plus(mu_c - curve_value(curve[:2], x), MIN_WIDTH)
    return pn, pn_pos, k, kp, mu, mu * pn_pos * np.linalg.norm(e), e, float(np.linalg.norm(v)), E


def velocity_gradient(F, q, r):
    """L_ij = dv_i/dx_j (cylindrical, screw frame) of the helically symmetric field (kernels.hpp)."""
    _, c, s, dc, ds = F.helix(r)
    h = F.h
    ur, w, un, urr, wr, unr, urz, wz, unz, _ = q
    vt = r * w - s * un
    vt_r = w + r * wr - ds * un - s * unr
    vt_z = r * wz - s * unz
    vz_r = -h * wr - dc * un - c * unr
    vz_z = -h * wz - c * unz
    return np.array([[urr, -h / r * urz - vt / r, -urz],
                     [vt_r, -h / r * vt_z + ur / r, -vt_z],
                     [vz_r, -h / r * vz_z, -vz_z]])


def short(msg):
    """solve's message up to the solver's part, the table named by its file name only."""
    return re.sub(r"/[^ :]*/(rheology[.]toml)", lambda m: m.group(1), msg.split(": converged")[0])


def curves_of(model, sets):
    """The wall-layer curves solve used: [material] --set keys, else the table entry the message
    names ("walls: layer law from PATH: NAME (...)"); None per wall when the law is off there."""
    msg = model.get("message", "")
    out = {"barrel": None, "shaft": None, "flight": None}
    if "walls: layer law" not in msg:
        return out
    var = "E" if "walls: layer law f(E)" in msg else "K"
    suffix = "_strain_rate_slip_limit" if var == "E" else "_lateral_slip_limit"
    given = {}
    for s in sets:
        key, _, val = s.partition("=")
        if key.startswith("material.") and key.endswith(suffix):
            pairs = json.loads(val)
            given[key[len("material."):-len(suffix)]] = (
                [float(a) for a, _ in pairs], [float(b) for _, b in pairs], var)
    fr = model["case"]["friction"]
    if given:
        for w in out:
            out[w] = given.get(w, given.get("wall"))
        return out
    head = msg.split("walls: layer law f(" + var + ") from ", 1)[1]
    path, rest = head.split(": ", 1)
    name = rest.split(" (", 1)[0]
    with open(path, "rb") as f:
        table = tomllib.load(f)
    entry = next(p for p in table["particles"] if p.get("name") == name)
    for w in out:
        for e in entry.get("wall", []):
            if abs(e["friction"] - fr[w]) <= 1e-4 * max(abs(e["friction"]), abs(fr[w])) + 1e-12 \
                    and (("strain_rate" if var == "E" else "lateral_ratio") in e):
                out[w] = ((e["strain_rate"], e["strain_rate_slip_limit"], "E") if var == "E" else
                          (e["lateral_ratio"], e["lateral_slip_limit"], "K"))
    return out


def bands(F, side, rb, pitch, rs, mu_c, curve, nb=8, nr=10):
    """Rows (label, P_n, K, K_perp, K_mean, mu_w, mobilised, slip) and the rebuilt barrel torque."""
    rows = []
    torque = 0.0
    if side in ("barrel", "shaft"):
        rr = F.r[-1] if side == "barrel" else F.r[0]
        for k in range(nb):
            lo, hi = k * pitch / nb / rb, (k + 1) * pitch / nb / rb
            zs = lo + (np.arange(40) + 0.5) * (hi - lo) / 40
            rows.append((f"{k / nb:.3f}-{(k + 1) / nb:.3f}",
                         [wall_point(F, side, rr, z, mu_c, curve) for z in zs]))
        if side == "barrel":
            # The torque exactly as solve integrates it: 3 Gauss points per element edge.
            for e in range((len(F.z) - 1) // 2):
                z0, z1 = F.z[2 * e], F.z[2 * e + 2]
                for g, wgt in zip(dp.GX, dp.GW):
                    zz = 0.5 * (z0 + z1) + 0.5 * (z1 - z0) * g
                    pt = wall_point(F, side, rr, zz, mu_c, curve)
                    torque += wgt * 0.5 * (z1 - z0) * pt[4] * pt[1] * pt[6][1]
    else:
        zz = F.z[0] if side == "leading" else F.z[-1]
        a = rs / rb
        for k in range(nr):
            lo, hi = a + k * (1 - a) / nr, a + (k + 1) * (1 - a) / nr
            xs = lo + (np.arange(8) + 0.5) * (hi - lo) / 8
            rows.append((f"{(lo - a) * rb / 1e-3:.2f}-{(hi - a) * rb / 1e-3:.2f}",
                         [wall_point(F, side, x, zz, mu_c, curve) for x in xs]))
    out = []
    for label, pts in rows:
        w = np.array([p[1] for p in pts])
        ws = max(w.sum(), 1e-30)
        avg = lambda i: float(np.sum([p[i] * p[1] for p in pts]) / ws)  # noqa: E731
        k, kp = avg(2), avg(3)
        mob = float(np.sum([p[5] for p in pts]) / ws)
        out.append((label, float(np.mean([p[0] for p in pts])), k, kp, 0.5 * (k + kp), avg(4), mob,
                    float(np.mean([p[7] for p in pts])), avg(8)))
    return out, 2 * math.pi * rb ** 3 * torque


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    exe = args.pop(0)
    sets, cases = [], []
    while args:
        a = args.pop(0)
        if a == "--set" and args:
            sets.append(args.pop(0))
        else:
            cases.append(a)
    if not cases:
        cases = sorted((os.path.basename(d) for d in os.listdir(CAMPAIGN)
                        if d.startswith("pd") and "_mu" in d and "gravity" not in d
                        and os.path.isdir(os.path.join(CAMPAIGN, d))),
                       key=lambda n: (int(n[2]), n))
    print("command: /usr/bin/python3 validation/sheared/wall_k.py " +
          " ".join([exe, *[f"--set {s}" for s in sets], *cases]))
    print()
    print("K = sigma_ss / sigma_nn (s the slip direction), K_perp = sigma_pp / sigma_nn (p = n x s), "
          "K_mean = (K + K_perp) / 2, compressive stresses; E = (s.D.s) d_p / |slip|, compression negative; "
          "P_n-weighted per band; P_n in the mean barrel "
          "normal stress; mu_w the wall law's friction; mobilised = friction / P_n; slip in omega r_b.")
    summary = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in cases:
            d = os.path.join(CAMPAIGN, name)
            extra = []
            for s in sets:
                extra += ["--set", s]
            m, fpath = dp.run_model(exe, d, tmp, extra)
            g = m["case"]["geometry"]
            rb, rs, pitch = g["barrel_diameter_m"] / 2, g["shaft_diameter_m"] / 2, g["pitch_m"]
            fr = m["case"]["friction"]
            F = dp.Field(fpath, rb, pitch, m["rheology"]["mu_s"], {})
            F.set_scale(m["case"]["operation"]["speed_rad_s"])
            F.dp = m["rheology"].get("particle_diameter_m", 0.0) / rb
            curves = curves_of(m, sets)
            print()
            print(f"## {name}")
            print()
            print(f"V_a/(omega r_b) {m['scaled_axial_velocity']:.4f}, phi_b {m['phi_b_deg']:.2f} deg, "
                  f"{m['status']}; {short(m['message'])}")
            means = {}
            for side, wall in (("barrel", "barrel"), ("shaft", "shaft"), ("leading", "flight"),
                               ("trailing", "flight")):
                rows, torque = bands(F, side, rb, pitch, rs, fr[wall], curves[wall])
                print()
                what = "zeta/p" if side in ("barrel", "shaft") else "(r - r_s)/d_p"
                print(f"{side} (contact friction {fr[wall]}"
                      f"{', layer law' if curves[wall] is not None and fr[wall] > 0 else ''}):")
                print()
                print(f"| {what} | P_n | K | K_perp | K_mean | E | mu_w | mobilised | slip |")
                print("|---|---|---|---|---|---|---|---|---|")
                for r in rows:
                    print(f"| {r[0]} | {r[1]:.3f} | {r[2]:.3f} | {r[3]:.3f} | {r[4]:.3f} | {r[8]:+.4f} | "
                          f"{r[5]:.3f} | {r[6]:.3f} | {r[7]:.3f} |")
                wts = np.array([max(r[1], 0.0) for r in rows])
                means[side] = float(np.sum(wts * np.array([r[2] for r in rows])) / max(wts.sum(), 1e-30))
                if side == "barrel":
                    print()
                    print(f"barrel torque rebuilt {torque:.5e} m^3, solve {m['torque_per_pressure_m3']:.5e}")
            summary.append((name, m["scaled_axial_velocity"], means))
    print()
    print("## P_n-weighted mean K per wall")
    print()
    print("| case | V_a | barrel | shaft | leading | trailing |")
    print("|---|---|---|---|---|---|")
    for name, va, k in summary:
        print(f"| {name} | {va:.4f} | {k['barrel']:.3f} | {k['shaft']:.3f} | {k['leading']:.3f} | "
              f"{k['trailing']:.3f} |")


if __name__ == "__main__":
    main()
