#!/usr/bin/python3
"""Where the sheared-flow model departs from the DEM campaign: profiles, wall stresses, torque.

  /usr/bin/python3 validation/sheared/diagnose_profiles.py SCREWFLOW [CASE ...] > validation/sheared/diagnosis.md

SCREWFLOW is the screwflow executable (e.g. build/screwflow); CASE names are directories of
validation/campaign (default: pd3_mu0.5 pd5_mu0.5 pd5_mu0.3 pd5_mu0). Needs numpy. For each case it
runs `SCREWFLOW solve CASE/case.toml --set model.kinematics=sheared --json --out-fields F.csv` (F in
a temporary directory), rebuilds the model's fields from the nodal values of F.csv with the model's
own Q2/Q1 interpolation and pointwise laws (docs/sheared.md sections 1-3: helical basis, velocity
gradient, regularised quasi-static mu(I) with eps = delta = 2e-2, P_n = P - n.tau.n), and compares
with the DEM's summary.json, profiles.csv and walls.csv (and seed2/ when present):

1. Radial profiles of v_theta and v_z in units of omega r_b, the model averaged over each DEM radial
   bin (volume weighted), the DEM's bin values (mass weighted) and the replica difference.
2. Per wall: mean normal stress in units of the mean barrel normal stress, mobilised friction
   (friction force / normal force), the torque about the axis on the material and the axial force
   on the material, per pitch and per unit mean barrel stress (m^3 and m^2). The DEM's wall shear
   is a magnitude (projected on each particle's slip); its direction is taken as the plug's: along
   -(cos phi_b e_theta + sin phi_b e_z) on the barrel (phi_b of the outer bin), along +t_h (the
   helix) on shaft and flights. The sums over the walls (zero in steady state) check that.
3. A split of V_a into the rotation part W and the cross-channel part u_n of the zeta-averaged
   velocity (v = u_t t + u_n n, u_t = sqrt(r^2 + h^2) W, screw frame).
4. Barrel and shaft along the channel (8 bands in zeta) and the flights by radius: P_n and the
   mobilised friction.
The rebuilt wall stresses are those of the local quasi-static law with the default regularisation;
each case prints the rebuilt barrel torque beside solve's torque_per_pressure_m3, which must agree
(they differ if the model's law or defaults change). The DEM's stress columns are walls.csv's.
Then, for the cases, sensitivity derivatives by `--set` (friction.barrel, .shaft, .flight, material.mu_s,
and the wall cell's slip limits as Coulomb coefficients): V_a, phi_b and the kinematic factor.
Before the cases, every zero-gravity campaign case: the V_a gap split into the plug angle and the
non-rigid kinematics, V_rigid(phi) = tan(a_b) tan(phi) / (tan(phi) + tan(a_b)) being the rigid plug's
V_a / (omega r_b) at the barrel-layer angle phi. After them, every DEM (r, zeta) map in
validation/stiffness/k*/CASE/fields.csv against the model solved on that case.toml: cross-section
means at each zeta and the per-cell difference of v_z.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

from dem_files import (fields_path, read_csv, read_fields, read_profiles, read_summary, read_walls,
                       summary_path)

HERE = os.path.dirname(os.path.abspath(__file__))
CAMPAIGN = os.path.join(HERE, "..", "campaign")
EPS = 2e-2      # rate regularisation, units of omega (sheared::Options default)
DELTA = 2e-2    # slip regularisation, units of omega r_b
PFLOOR = 1e-3   # smooth positive part of P
GX = np.array([-0.77459666924148337704, 0.0, 0.77459666924148337704])
GW = np.array([5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0])


class Field:
    """The model's solution rebuilt from --out-fields (scaled: r_b, omega r_b, mean barrel P_n)."""

    def __init__(self, path, rb, pitch, mu_s, walls_mu):
        c = read_csv(path)
        self.rb = rb
        r = np.unique(c["r_m"]) / rb
        z = np.unique(c["zeta_m"]) / rb
        nr, nz = len(r), len(z)
        self.r, self.z = r, z
        self.h = pitch / (2 * math.pi) / rb
        self.mu_s = mu_s
        self.walls_mu = walls_mu  # shaft, barrel, leading, trailing
        idx = lambda a: a.reshape(nz, nr)  # index j * nr + i
        vr = idx(c["v_r_m_s"]) / 1.0
        vt = idx(c["v_theta_m_s"])
        vz = idx(c["v_z_m_s"])
        self.P = idx(c["pressure_scaled"])
        self.vscale = None
        self.vr, self.vt_lab, self.vz = vr, vt, vz

    def set_scale(self, omega):
        s = omega * self.rb
        R = self.r[None, :]
        rho = np.sqrt(R ** 2 + self.h ** 2)
        cs, sn = R / rho, self.h / rho
        vt = self.vt_lab / s - R          # screw frame
        vz = self.vz / s
        self.ur = self.vr / s
        self.W = (cs * vt - sn * vz) / rho
        self.un = -(R * vz + self.h * vt) / rho

    # element and reference coordinate of a point
    @staticmethod
    def _loc(nodes, x):
        ne = (len(nodes) - 1) // 2
        e = 0
        while e < ne - 1 and x > nodes[2 * e + 2]:
            e += 1
        x0, x1 = nodes[2 * e], nodes[2 * e + 2]
        return e, 2 * (x - x0) / (x1 - x0) - 1, 0.5 * (x1 - x0)

    @staticmethod
    def _q2(x):
        return (np.array([0.5 * x * (x - 1), 1 - x * x, 0.5 * x * (x + 1)]),
                np.array([x - 0.5, -2 * x, x + 0.5]))

    def q(self, r, zeta):
        """(u_r, W, u_n, d/dr x3, d/dzeta x3, P) at (r, zeta), scaled."""
        er, xi, jr = self._loc(self.r, r)
        ez, eta, jz = self._loc(self.z, zeta)
        a, da = self._q2(xi)
        b, db = self._q2(eta)
        sl = (slice(2 * ez, 2 * ez + 3), slice(2 * er, 2 * er + 3))
        out = []
        for F in (self.ur, self.W, self.un):
            blk = F[sl]  # [b, a]
            out.append(b @ blk @ a)
        for F in (self.ur, self.W, self.un):
            out.append(b @ F[sl] @ da / jr)
        for F in (self.ur, self.W, self.un):
            out.append(db @ F[sl] @ a / jz)
        Pv = self.P[2 * ez:2 * ez + 3:2, 2 * er:2 * er + 3:2]  # vertex values
        ma = np.array([0.5 * (1 - xi), 0.5 * (1 + xi)])
        mb = np.array([0.5 * (1 - eta), 0.5 * (1 + eta)])
        out.append(mb @ Pv @ ma)
        return np.array(out)

    def helix(self, r):
        rho = math.hypot(r, self.h)
        return rho, r / rho, self.h / rho, self.h ** 2 / rho ** 3, -self.h * r / rho ** 3

    def cyl(self, q, r):
        rho, c, s, _, _ = self.helix(r)
        return np.array([q[0], r * q[1] - s * q[2], -self.h * q[1] - c * q[2]])

    def tau(self, q, r):
        rho, c, s, dc, ds = self.helix(r)
        h = self.h
        ur, w, un, urr, wr, unr, urz, wz, unz, p = q
        vt = r * w - s * un
        vt_r = w + r * wr - ds * un - s * unr
        vt_z = r * wz - s * unz
        vz_r = -h * wr - dc * un - c * unr
        vz_z = -h * wz - c * unz
        L = np.array([[urr, -h / r * urz - vt / r, -urz],
                      [vt_r, -h / r * vt_z + ur / r, -vt_z],
                      [vz_r, -h / r * vz_z, -vz_z]])
        D = 0.5 * (L + L.T)
        div = np.trace(L)
        D -= np.eye(3) * div / 3
        gdot = math.sqrt(2 * np.sum(D * D) + EPS ** 2)
        ppos = 0.5 * (p + math.sqrt(p * p + PFLOOR ** 2))
        return 2 * self.mu_s * ppos / gdot * D, math.sqrt(2 * np.sum(D * D))

    def traction(self, side, r, zeta):
        """Force per area on the material from the wall (cylindrical), its normal stress P_n,
        and the friction magnitude."""
        q = self.q(r, zeta)
        rho, c, s, _, _ = self.helix(r)
        n = {"shaft": np.array([-1.0, 0, 0]), "barrel": np.array([1.0, 0, 0]),
             "leading": np.array([0, s, c]), "trailing": np.array([0, -s, -c])}[side]
        t, _ = self.tau(q, r)
        pn = q[9] - n @ t @ n
        v = self.cyl(q, r)
        if side == "barrel":
            v[1] += 1.0
        mu = self.walls_mu[side]
        load = mu * 0.5 * (pn + math.sqrt(pn * pn + PFLOOR ** 2))
        fr = -load * v / math.sqrt(v @ v + DELTA ** 2)
        return -pn * n + fr, pn, float(np.linalg.norm(fr))

    def walls(self):
        """Per wall: area, normal force, friction force, torque (z) and axial force on the material,
        per unit dtheta, scaled; by 3-point Gauss on every element edge."""
        out = {}
        rs, rbs = self.r[0], self.r[-1]
        for side in ("barrel", "shaft", "leading", "trailing"):
            A = N = Fr = T = Fz = 0.0
            if side in ("barrel", "shaft"):
                rr = rbs if side == "barrel" else rs
                for e in range((len(self.z) - 1) // 2):
                    z0, z1 = self.z[2 * e], self.z[2 * e + 2]
                    for g, wgt in zip(GX, GW):
                        zz = 0.5 * (z0 + z1) + 0.5 * (z1 - z0) * g
                        dA = wgt * 0.5 * (z1 - z0) * rr
                        f, pn, fm = self.traction(side, rr, zz)
                        A += dA; N += pn * dA; Fr += fm * dA
                        T += rr * f[1] * dA; Fz += f[2] * dA
            else:
                zz = self.z[0] if side == "leading" else self.z[-1]
                for e in range((len(self.r) - 1) // 2):
                    r0, r1 = self.r[2 * e], self.r[2 * e + 2]
                    for g, wgt in zip(GX, GW):
                        rr = 0.5 * (r0 + r1) + 0.5 * (r1 - r0) * g
                        dA = wgt * 0.5 * (r1 - r0) * math.hypot(rr, self.h)
                        f, pn, fm = self.traction(side, rr, zz)
                        A += dA; N += pn * dA; Fr += fm * dA
                        T += rr * f[1] * dA; Fz += f[2] * dA
            out[side] = dict(area=A, normal=N, friction=Fr, torque=T, axial=Fz)
        return out

    def zeta_mean(self, r):
        """zeta-averaged (v_theta_lab, v_z, W, u_n) at r, scaled (Gauss on each zeta element)."""
        acc = np.zeros(4)
        L = self.z[-1] - self.z[0]
        for e in range((len(self.z) - 1) // 2):
            z0, z1 = self.z[2 * e], self.z[2 * e + 2]
            for g, wgt in zip(GX, GW):
                zz = 0.5 * (z0 + z1) + 0.5 * (z1 - z0) * g
                q = self.q(r, zz)
                v = self.cyl(q, r)
                acc += wgt * 0.5 * (z1 - z0) * np.array([v[1] + r, v[2], q[1], q[2]])
        return acc / L

    def bin_mean(self, r0, r1, n=24):
        rr = np.linspace(r0, r1, n + 1)
        rr = 0.5 * (rr[1:] + rr[:-1])
        vals = np.array([self.zeta_mean(x) for x in rr])
        return (vals * rr[:, None]).sum(0) / rr.sum()


def run_model(exe, case_dir, tmp, extra=()):
    fields = os.path.join(tmp, os.path.basename(case_dir) + ".csv")
    cmd = [exe, "solve", os.path.join(case_dir, "case.toml"), "--set", "model.kinematics=sheared",
           *extra, "--json", "--out-fields", fields]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if not p.stdout.strip():
        sys.exit(f"{case_dir}: {p.stderr.strip()}")
    return json.loads(p.stdout), fields


def dem_walls(d, rb, rs, pitch):
    """Per wall of a DEM run: area, normal, friction, torque and axial force on the material, per
    unit dtheta, scaled by r_b and the mean barrel pressure (directions as in the docstring)."""
    w = read_walls(d)
    s = read_summary(d)
    pb = s["mean_barrel_pressure_pa"]
    h = pitch / (2 * math.pi)
    phi = math.radians(s["phi_b_deg"])
    out = {}
    for side in ("barrel", "shaft", "leading", "trailing"):
        m = w["surface"] == side
        c = w["coordinate_m"][m]
        P = w["pressure_pa"][m] / pb
        S = w["shear_pa"][m] / pb
        width = c[1] - c[0]
        if side in ("barrel", "shaft"):
            rr = rb if side == "barrel" else rs
            dA = np.full(len(c), rr * width)
            if side == "barrel":
                t_theta = -S * math.cos(phi)
                f_z = -S * math.sin(phi)
            else:
                a = math.atan2(h, rr)
                t_theta = S * math.cos(a)
                f_z = -S * math.sin(a)
            T = np.sum(rr * t_theta * dA)
            Fz = np.sum(f_z * dA)
        else:
            lo, hi = c - 0.5 * width, c + 0.5 * width
            arc = lambda x: 0.5 * (x * np.sqrt(x * x + h * h) + h * h * np.arcsinh(x / h))
            dA = arc(hi) - arc(lo)
            a = np.arctan2(h, c)
            sgn = 1.0 if side == "trailing" else -1.0
            t_theta = sgn * P * np.sin(a) + S * np.cos(a)
            f_z = sgn * P * np.cos(a) - S * np.sin(a)
            T = np.sum(c * t_theta * dA)
            Fz = np.sum(f_z * dA)
        sc = rb * rb
        out[side] = dict(area=np.sum(dA) / sc, normal=np.sum(P * dA) / sc,
                         friction=np.sum(S * dA) / sc, torque=T / sc / rb, axial=Fz / sc)
    return out, s


def wall_profiles(F, d, rb, rs, pitch, nb=8):
    """Barrel and shaft P_n(zeta) and friction/P_n in nb zeta bands; flights P_n(r) in the DEM's
    radial bins; DEM (walls.csv bins merged, force-weighted) against the model (Gauss sampled)."""
    w = read_walls(d)
    pb = read_summary(d)["mean_barrel_pressure_pa"]
    print()
    print(f"Barrel and shaft along the channel, {nb} bands from the leading (zeta = 0) to the trailing"
          " flight: mean P_n and friction / P_n (DEM: shear on the slip direction / pressure):")
    print()
    print("| wall | band zeta/p | DEM P_n | model P_n | DEM mu | model mu | model slip/(omega r_b) |")
    print("|---|---|---|---|---|---|---|")
    for side in ("barrel", "shaft"):
        m = w["surface"] == side
        c, P, S = w["coordinate_m"][m], w["pressure_pa"][m] / pb, w["shear_pa"][m] / pb
        rr = 1.0 if side == "barrel" else F.r[0]
        for k in range(nb):
            lo, hi = k * pitch / nb, (k + 1) * pitch / nb
            sel = (c >= lo) & (c < hi)
            dP = P[sel].mean()
            dmu = S[sel].sum() / max(P[sel].sum(), 1e-30)
            zs = np.linspace(lo, hi, 41)[:-1] / rb + 0.5 * (hi - lo) / 40 / rb
            vals = [F.traction(side, rr, z) for z in zs]
            mP = np.mean([v[1] for v in vals])
            mmu = np.sum([v[2] for v in vals]) / max(np.sum([v[1] for v in vals]), 1e-30)
            slips = []
            for z in zs:
                q = F.q(rr, z)
                v = F.cyl(q, rr)
                if side == "barrel":
                    v[1] += 1.0
                slips.append(np.linalg.norm(v))
            print(f"| {side} | {lo / pitch:.3f}-{hi / pitch:.3f} | {dP:.3f} | {mP:.3f} | {dmu:.3f} | "
                  f"{mmu:.3f} | {np.mean(slips):.3f} |")
    print()
    print("Flights by radius (the DEM's radial bins): P_n and friction / P_n:")
    print()
    print("| r/d_p from shaft | DEM P_n leading | model | DEM P_n trailing | model | DEM mu trailing | model |")
    print("|---|---|---|---|---|---|---|")
    ml, mt = w["surface"] == "leading", w["surface"] == "trailing"
    c = w["coordinate_m"][mt]
    width = c[1] - c[0]
    for k in range(len(c)):
        lo, hi = (c[k] - 0.5 * width) / rb, (c[k] + 0.5 * width) / rb
        rs_ = np.linspace(lo, hi, 9)[:-1] + (hi - lo) / 16
        lv = [F.traction("leading", x, F.z[0]) for x in rs_]
        tv = [F.traction("trailing", x, F.z[-1]) for x in rs_]
        Pt = np.mean([v[1] for v in tv])
        mut = np.sum([v[2] for v in tv]) / max(np.sum([v[1] for v in tv]), 1e-30)
        dPt = w["pressure_pa"][mt][k] / pb
        dmt = w["shear_pa"][mt][k] / max(w["pressure_pa"][mt][k], 1e-30)
        print(f"| {(c[k] - rs) / 1e-3:.2f} | {w['pressure_pa'][ml][k] / pb:.3f} | "
              f"{np.mean([v[1] for v in lv]):.3f} | {dPt:.3f} | {Pt:.3f} | {dmt:.3f} | {mut:.3f} |")


def fmt(x, n=4):
    return f"{x:.{n}f}"


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    exe = args.pop(0)
    cases = args or ["pd3_mu0.5", "pd5_mu0.5", "pd5_mu0.3", "pd5_mu0"]
    print("command: /usr/bin/python3 validation/sheared/diagnose_profiles.py " +
          " ".join([exe, *args]))
    print()
    print("Model: `solve CASE --set model.kinematics=sheared` (default mesh 6 x 12, eps = delta = 2e-2,"
          " mu_s from rheology.toml); DEM: validation/campaign/CASE (seed 1) and seed2/CASE.")
    print("Velocities in omega r_b; stresses in the mean barrel normal stress; forces and torques on"
          " the material per pitch (2 pi x per unit dtheta) in r_b^2 and r_b^3 (times mean barrel"
          " stress).")
    with tempfile.TemporaryDirectory() as tmp:
        split_table(exe)
        for name in cases:
            d = os.path.join(CAMPAIGN, name)
            d2 = os.path.join(CAMPAIGN, "seed2", name)
            m, fpath = run_model(exe, d, tmp)
            g = m["case"]["geometry"]
            rb, rs = g["barrel_diameter_m"] / 2, g["shaft_diameter_m"] / 2
            pitch = g["pitch_m"]
            omega = m["case"]["operation"]["speed_rad_s"]
            fr = m["case"]["friction"]
            mu = {"barrel": fr["barrel"], "shaft": fr["shaft"], "leading": fr["flight"],
                  "trailing": fr["flight"]}
            F = Field(fpath, rb, pitch, m["rheology"]["mu_s"], mu)
            F.set_scale(omega)
            prof = read_profiles(d)
            prof2 = read_profiles(d2) if os.path.isdir(d2) else None
            s1 = read_summary(d)
            s2 = read_summary(d2) if prof2 is not None else None
            vs = omega * rb
            print()
            print(f"## {name}")
            print()
            va2 = f", seed2 {s2['scaled_axial_velocity']:.4f}" if s2 else ""
            print(f"V_a/(omega r_b): DEM {s1['scaled_axial_velocity']:.4f} +- "
                  f"{s1['scaled_axial_velocity_stderr']:.4f}{va2}; model {m['scaled_axial_velocity']:.4f}"
                  f" ({100 * (m['scaled_axial_velocity'] / s1['scaled_axial_velocity'] - 1):+.1f} %). "
                  f"phi_b: DEM {s1['phi_b_deg']:.2f} deg, model {m['phi_b_deg']:.2f} deg. "
                  f"model status {m['status']}.")
            print()
            # profiles
            r = prof["r_m"]
            wbin = r[1] - r[0]
            print("| r/d_p from shaft | DEM nu | DEM v_theta | model v_theta | diff | DEM v_z | model v_z | diff |"
                  " seed2-seed1 v_theta, v_z | DEM Omega/omega | model Omega/omega |")
            print("|---|---|---|---|---|---|---|---|---|---|---|")
            dem_vz_vol = []
            mod = []
            for k in range(len(r)):
                mb = F.bin_mean((r[k] - 0.5 * wbin) / rb, (r[k] + 0.5 * wbin) / rb)
                mod.append(mb)
                dt = prof["v_theta_m_s"][k] / vs
                dz = prof["v_z_m_s"][k] / vs
                rep = ""
                if prof2 is not None:
                    rep = (f"{(prof2['v_theta_m_s'][k] - prof['v_theta_m_s'][k]) / vs:+.4f}, "
                           f"{(prof2['v_z_m_s'][k] - prof['v_z_m_s'][k]) / vs:+.4f}")
                rsc = r[k] / rb
                print(f"| {(r[k] - rs) / 1e-3:.2f} | {prof['solid_fraction'][k]:.2f} | {dt:.4f} | "
                      f"{mb[0]:.4f} | {mb[0] - dt:+.4f} | {dz:.4f} | {mb[1]:.4f} | {mb[1] - dz:+.4f} | "
                      f"{rep} | {dt / rsc:.3f} | {mb[0] / rsc:.3f} |")
            mod = np.array(mod)
            rr = r / rb
            nu = prof["solid_fraction"]
            vz = prof["v_z_m_s"] / vs
            va_vol = np.sum(vz * rr) / np.sum(rr)
            va_mass = np.sum(nu * vz * rr) / np.sum(nu * rr)
            va_mod_bins = np.sum(mod[:, 1] * rr) / np.sum(rr)
            print()
            print(f"V_a from the bins: DEM volume-weighted {va_vol:.4f}, mass-weighted {va_mass:.4f} "
                  f"(summary {s1['scaled_axial_velocity']:.4f}); model volume-weighted {va_mod_bins:.4f}.")
            # regions
            def region(lo, hi):
                sel = (r - rs >= lo * 1e-3) & (r - rs < hi * 1e-3)
                wts = rr[sel]
                return (np.sum(vz[sel] * wts), np.sum(mod[sel, 1] * wts), np.sum(rr))
            parts = []
            for lo, hi, lab in ((0, 1.05, "shaft layer (bins 1-2)"), (1.05, 4.2, "core (bins 3-8)"),
                                (4.2, 9, "barrel layer (bins 9-10)")):
                a, b, tot = region(lo, hi)
                parts.append(f"{lab}: DEM {a / tot:.4f}, model {b / tot:.4f}, model-DEM {(b - a) / tot:+.4f}")
            print("Contributions to volume-weighted V_a: " + "; ".join(parts) + ".")
            # W / u_n split (screw frame)
            h = F.h
            rho = np.sqrt(rr ** 2 + h ** 2)
            vt_s = prof["v_theta_m_s"] / vs - rr
            Wd = (rr / rho * vt_s - h / rho * vz) / rho
            und = -(rr * vz + h * vt_s) / rho
            print()
            print("Screw-frame split of the zeta-averaged velocity, v_z = -h W - cos(a) u_n "
                  f"(h/r_b = {h:.4f}):")
            print()
            print("| r/d_p from shaft | DEM -hW | model -hW | DEM -cos(a) u_n | model -cos(a) u_n |")
            print("|---|---|---|---|---|")
            for k in range(len(r)):
                print(f"| {(r[k] - rs) / 1e-3:.2f} | {-h * Wd[k]:.4f} | {-h * mod[k, 2]:.4f} | "
                      f"{-rr[k] / rho[k] * und[k]:+.4f} | {-rr[k] / math.hypot(rr[k], h) * mod[k, 3]:+.4f} |")
            # walls
            mw = F.walls()
            dw, _ = dem_walls(d, rb, rs, pitch)
            dw2 = dem_walls(d2, rb, rs, pitch)[0] if prof2 is not None else None
            print()
            print(f"Walls (per pitch; model torque_per_pressure_m3 = {m['torque_per_pressure_m3']:.4e} "
                  f"= {m['torque_per_pressure_m3'] / rb ** 3:.4f} r_b^3):")
            print()
            print("| wall | mean P_n DEM | model | mobilised mu DEM | model | torque DEM | seed2 | model |"
                  " axial force DEM | model |")
            print("|---|---|---|---|---|---|---|---|---|---|")
            tp = 2 * math.pi
            sums = [0, 0, 0, 0]
            for side in ("barrel", "shaft", "leading", "trailing"):
                a, b = dw[side], mw[side]
                t2 = f"{tp * dw2[side]['torque']:+.3f}" if dw2 else ""
                print(f"| {side} | {a['normal'] / a['area']:.3f} | {b['normal'] / b['area']:.3f} | "
                      f"{a['friction'] / max(a['normal'], 1e-30):.3f} | "
                      f"{b['friction'] / max(b['normal'], 1e-30):.3f} | {tp * a['torque']:+.3f} | {t2} | "
                      f"{tp * b['torque']:+.3f} | {tp * a['axial']:+.3f} | {tp * b['axial']:+.3f} |")
                sums[0] += tp * a['torque']; sums[1] += tp * b['torque']
                sums[2] += tp * a['axial']; sums[3] += tp * b['axial']
            print(f"| sum (0 in steady state) | | | | | {sums[0]:+.3f} | | {sums[1]:+.3f} | "
                  f"{sums[2]:+.3f} | {sums[3]:+.3f} |")
            scr_d = sum(tp * dw[s_]["torque"] for s_ in ("shaft", "leading", "trailing"))
            scr_m = sum(tp * mw[s_]["torque"] for s_ in ("shaft", "leading", "trailing"))
            print()
            print(f"Torque: barrel DEM {tp * dw['barrel']['torque']:+.3f}, model {tp * mw['barrel']['torque']:+.3f};"
                  f" screw DEM {scr_d:+.3f}, model {scr_m:+.3f} r_b^3 (mean barrel stress units).")
            wall_profiles(F, d, rb, rs, pitch)
            tot_d = sum(dw[s_]["normal"] for s_ in dw)
            tot_m = sum(mw[s_]["normal"] for s_ in mw)
            print("Share of the total normal force: " + "; ".join(
                f"{s_} DEM {dw[s_]['normal'] / tot_d:.3f} model {mw[s_]['normal'] / tot_m:.3f}"
                for s_ in dw) + ".")

        sensitivity(exe, cases)
        map_tables(exe, tmp)


def sensitivity(exe, cases):
    print()
    print("## Sensitivity by --set (model V_a / (omega r_b), phi_b in deg, V_a / V_rigid(phi_b))")
    print()
    print("| case | --set | V_a | change | vs DEM | phi_b | V_a/V_rigid |")
    print("|---|---|---|---|---|---|---|")
    for name in cases:
        d = os.path.join(CAMPAIGN, name)
        s = read_summary(d)
        with open(os.path.join(d, "case.toml")) as f:
            text = f.read()
        mu = 0.0
        for line in text.splitlines():
            if line.strip().startswith("shaft") and "=" in line and "diameter" not in line:
                mu = float(line.split("=")[1].split("#")[0])
        slip = {0.5: 0.199, 0.3: 0.249, 0.0: 0.0}.get(mu, mu)
        exps = [[], ["friction.barrel=0.45"], ["friction.barrel=0.55"], ["friction.barrel=0.40"],
                ["material.mu_s=0.3362"], ["material.mu_s=0.3762"], ["friction.barrel=0.199"]]
        if mu > 0:
            exps += [[f"friction.shaft={mu - 0.05:g}"], [f"friction.flight={mu - 0.05:g}"],
                     ["friction.shaft=0.3562"], ["friction.flight=0.3562"],
                     [f"friction.shaft={slip}", f"friction.flight={slip}"],
                     ["friction.barrel=0.199", f"friction.shaft={slip}", f"friction.flight={slip}"]]
        base = None
        for e in exps:
            cmd = [exe, "solve", os.path.join(d, "case.toml"), "--set", "model.kinematics=sheared"]
            for kv in e:
                cmd += ["--set", kv]
            p = subprocess.run(cmd + ["--json"], capture_output=True, text=True)
            if not p.stdout.strip():
                print(f"| {name} | {' '.join(e)} | failed: {p.stderr.strip()} | | | | |")
                continue
            m = json.loads(p.stdout)
            va = m["scaled_axial_velocity"]
            if base is None:
                base = va
            tan_ab = math.tan(math.radians(m["alpha_b_deg"]))
            fac = va / v_rigid(m["phi_b_deg"], tan_ab) if m["phi_b_deg"] > 0 else float("nan")
            st = "" if m["status"] == "converged" else f" ({m['status']})"
            print(f"| {name} | {' '.join(e) or 'as the case'} | {va:.4f}{st} | {va - base:+.4f} | "
                  f"{100 * (va / s['scaled_axial_velocity'] - 1):+.1f} % | {m['phi_b_deg']:.2f} | {fac:.3f} |")


def v_rigid(phi_deg, tan_ab):
    t = math.tan(math.radians(phi_deg))
    return tan_ab * t / (t + tan_ab)


def split_table(exe):
    print()
    print("## The gap split: plug angle x non-rigid kinematics (all zero-gravity cases)")
    print()
    print("model/DEM = [V_rigid(phi_model) / V_rigid(phi_DEM)] x [(V_a / V_rigid) model / (V_a / V_rigid) DEM]")
    print()
    print("| case | DEM V_a | model V_a | gap | DEM phi_b | model phi_b | phi part | DEM V_a/V_rigid |"
          " model V_a/V_rigid | kinematic part |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    names = []
    for d in os.listdir(CAMPAIGN):
        if d.startswith("pd") and "_mu" in d and "gravity" not in d:
            names.append(d)
    names.sort(key=lambda n: (float(n[2:n.index("_")]), float(n[n.index("_mu") + 3:])))
    for name in names:
        d = os.path.join(CAMPAIGN, name)
        s = read_summary(d)
        p = subprocess.run([exe, "solve", os.path.join(d, "case.toml"), "--set",
                            "model.kinematics=sheared", "--json"], capture_output=True, text=True)
        if not p.stdout.strip():
            sys.exit(f"{name}: {p.stderr.strip()}")
        m = json.loads(p.stdout)
        tan_ab = math.tan(math.radians(m["alpha_b_deg"]))
        vd, vm = s["scaled_axial_velocity"], m["scaled_axial_velocity"]
        rd, rm = v_rigid(s["phi_b_deg"], tan_ab), v_rigid(m["phi_b_deg"], tan_ab)
        print(f"| {name} | {vd:.4f} | {vm:.4f} | {100 * (vm / vd - 1):+.1f} % | {s['phi_b_deg']:.2f} | "
              f"{m['phi_b_deg']:.2f} | {100 * (rm / rd - 1):+.1f} % | {vd / rd:.3f} | {vm / rm:.3f} | "
              f"{100 * ((vm / rm) / (vd / rd) - 1):+.1f} % |")


def map_tables(exe, tmp):
    root = os.path.join(HERE, "..", "stiffness")
    if not os.path.isdir(root):
        return
    for k in sorted(os.listdir(root)):
        kd = os.path.join(root, k)
        if not os.path.isdir(kd):
            continue
        for name in sorted(os.listdir(kd)):
            d = os.path.join(kd, name)
            if not (os.path.isfile(fields_path(d)) and os.path.isfile(summary_path(d))):
                continue
            m, mf = run_model(exe, d, tmp)
            g = m["case"]["geometry"]
            rb, rs, pitch = g["barrel_diameter_m"] / 2, g["shaft_diameter_m"] / 2, g["pitch_m"]
            omega = m["case"]["operation"]["speed_rad_s"]
            fr = m["case"]["friction"]
            F = Field(mf, rb, pitch, m["rheology"]["mu_s"],
                      {"barrel": fr["barrel"], "shaft": fr["shaft"], "leading": fr["flight"],
                       "trailing": fr["flight"]})
            F.set_scale(omega)
            dem = read_fields(d)
            s = read_summary(d)
            pb = s["mean_barrel_pressure_pa"]
            vs = omega * rb
            print()
            print(f"## DEM (r, zeta) map: validation/stiffness/{k}/{name}")
            print()
            print(f"V_a: DEM {s['scaled_axial_velocity']:.4f} +- {s['scaled_axial_velocity_stderr']:.4f}, "
                  f"model {m['scaled_axial_velocity']:.4f}. Cross-section means at each zeta (DEM mass "
                  "weighted; model r-weighted; Omega the angular-momentum mean; P in the mean barrel stress,"
                  " the DEM's tr(sigma)/3):")
            print()
            print("Barrel: mobilised friction per zeta bin (DEM walls.csv bins merged; model wall law) and the"
                  " DEM's first-layer / second-layer speed (outer radial bin over the third from the barrel).")
            print()
            print("| zeta/p | DEM v_z | model v_z | DEM Omega/omega | model | DEM P | model P | DEM barrel mu |"
                  " model | DEM layer speed ratio |")
            print("|---|---|---|---|---|---|---|---|---|---|")
            wl = read_walls(d)
            sb = wl["surface"] == "barrel"
            wc, wp, wsh = wl["coordinate_m"][sb], wl["pressure_pa"][sb], wl["shear_pa"][sb]
            r = np.unique(dem["r_m"])
            zs = np.unique(dem["zeta_m"])
            dz = zs[1] - zs[0]
            dr = r[1] - r[0]
            cell = {}
            rr = np.linspace(rs, rb, 41) / rb
            rr = 0.5 * (rr[1:] + rr[:-1])
            for zz in zs:
                sel = dem["zeta_m"] == zz
                mass, rc = dem["mass_kg"][sel], dem["r_m"][sel]
                dvz = np.sum(mass * dem["v_z_m_s"][sel]) / mass.sum() / vs
                dom = np.sum(mass * dem["v_theta_m_s"][sel] * rc) / np.sum(mass * rc * rc) / omega
                dp = np.sum(dem["pressure_pa"][sel] * rc) / rc.sum() / pb
                vals = []
                for x in rr:
                    q = F.q(x, zz / rb)
                    v = F.cyl(q, x)
                    vals.append((v[2], (v[1] + x) * x, x * x, q[9]))
                vals = np.array(vals)
                band = (wc >= zz - 0.5 * dz) & (wc < zz + 0.5 * dz)
                dmu = wsh[band].sum() / wp[band].sum() if wp[band].sum() > 0 else float("nan")
                zq = np.linspace(zz - 0.5 * dz, zz + 0.5 * dz, 9)[1:-1] / rb
                tr = [F.traction("barrel", 1.0, x) for x in zq]
                mmu = sum(t[2] for t in tr) / max(sum(t[1] for t in tr), 1e-30)
                speed = lambda rad: math.hypot(dem["v_theta_m_s"][sel][rc == rad][0],
                                               dem["v_z_m_s"][sel][rc == rad][0])
                ratio = speed(r[-1]) / speed(r[-3])
                print(f"| {zz / pitch:.3f} | {dvz:.3f} | {np.sum(vals[:, 0] * rr) / rr.sum():.3f} | "
                      f"{dom:.3f} | {np.sum(vals[:, 1] * rr) / np.sum(vals[:, 2] * rr):.3f} | {dp:.2f} | "
                      f"{np.sum(vals[:, 3] * rr) / rr.sum():.2f} | {dmu:.3f} | {mmu:.3f} | {ratio:.2f} |")
                for rc_, vz_ in zip(rc, dem["v_z_m_s"][sel]):
                    acc = n = 0.0
                    for a in (-0.375, -0.125, 0.125, 0.375):
                        for b in (-0.375, -0.125, 0.125, 0.375):
                            x, y = (rc_ + a * dr) / rb, (zz + b * dz) / rb
                            acc += F.cyl(F.q(x, y), x)[2] * x
                            n += x
                    cell[(zz, rc_)] = acc / n - vz_ / vs
            print()
            print("Model - DEM v_z per cell (omega r_b); rows zeta/p, columns (r - r_s)/d_p:")
            print()
            print("| zeta/p | " + " | ".join(f"{(x - rs) / 1e-3:.2f}" for x in r) + " |")
            print("|---" * (len(r) + 1) + "|")
            for zz in zs:
                print(f"| {zz / pitch:.3f} | " + " | ".join(f"{cell[(zz, x)]:+.3f}" for x in r) + " |")


if __name__ == "__main__":
    main()
