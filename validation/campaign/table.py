#!/usr/bin/env python3
"""The campaign table of validation/README.md, from `screwflow validate --json` output.

  validation/campaign/table.py [validation/campaign/validate.json]

Relative error of V_a / (omega r_b), model against DEM, in per cent, as "contact friction / mobilised
friction"; "stick" where the closure predicts no flow. Also the rigid plug's V_a at the DEM's own phi_b
and the DEM / rigid-plug ratio, and the (Fz) and exact-relation residuals of the DEM's wall tractions.
"""
import json
import sys



def closures(report):
    """The closures of the table: those the report judged, in report order ("closures"; a report
    written before that key existed: the names its cases' predictions carry), without the
    frictionless one (its closed form is the reference of every row, not a column)."""
    names = report.get("closures") or [k for k in report["cases"][0]["model"] if "@" not in k]
    return [name for name in names if name != "frictionless"]


def err(m):
    if m is None:
        return "-"
    if m["status"] == "stick":
        return "stick"
    if m["relative_error"] is None:  # the prediction did not solve
        return "-"
    return f"{100 * m['relative_error']:+.0f}"


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "validation/campaign/validate.json"
    with open(path) as f:
        j = json.load(f)
    names = closures(j)
    head = ["dataset", "DEM V_a/(ω r_b)", "φ_b °", "rigid plug at φ_b (DEM/plug)",
            "mobilised μ b/s/f", *names, "Fz, exact residual", "pass"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for c in j["cases"]:
        d, mob, res = c["dem"], c["mobilised_friction"], c["residuals"]
        row = [c["name"] + (" (cal.)" if c["calibration_case"] else ""),
               f"{d['scaled_axial_velocity']:.4f} ± {d['scaled_axial_velocity_stderr']:.4f}",
               f"{d['phi_b_deg']:.1f}",
               f"{d['rigid_plug_scaled_axial_velocity']:.4f} "
               f"({d['scaled_axial_velocity'] / d['rigid_plug_scaled_axial_velocity']:.2f})",
               f"{mob['barrel']:.2f}/{mob['shaft']:.2f}/{mob['flight']:.2f}"]
        for name in names:
            row.append(f"{err(c['model'].get(name))} / {err(c['model'].get(name + '@mobilised'))}")
        row.append(f"{res['fz_over_rb_p']:+.3f}, {res['exact_over_rb2_p']:+.3f}")
        row.append("yes" if c["pass"] else "no")
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
