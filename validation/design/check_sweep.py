#!/usr/bin/env python3
"""Re-solve the rows of a `screwflow sweep` CSV one by one with `screwflow solve --json` and compare.

Usage: check_sweep.py SCREWFLOW CASE.toml SWEEP.csv [--rows N]

For each checked row the swept values (columns sweep.<key>) and the row's requested closure are passed
as --set overrides. geometry.pitch_ratio on a case file that gives geometry.pitch (or the reverse) is
a contradictory-keys error for --set, so the pitch is then passed in the form the file uses, taken
from the row's case.geometry.pitch_m. Every numeric column must agree to a relative 1e-12 (they are
written shortest-round-trip, so in practice exactly), every text column exactly. Prints the largest
discharge of each closure, then PASS or FAIL; exit status 0 on PASS.
"""
import csv
import json
import subprocess
import sys


def flatten(obj, prefix, out):
    for k, v in obj.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            flatten(v, key, out)
        elif not isinstance(v, list):
            out[key] = v


def solve(exe, case, sets):
    args = [exe, "solve", case, "--json"]
    for s in sets:
        args += ["--set", s]
    p = subprocess.run(args, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def main():
    if len(sys.argv) < 4:
        print(__doc__)
        return 2
    exe, case, path = sys.argv[1:4]
    rows_to_check = int(sys.argv[5]) if len(sys.argv) > 5 and sys.argv[4] == "--rows" else 20
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    step = max(1, len(rows) // rows_to_check)
    bad = 0
    for row in rows[::step]:
        sets = [f"{k[len('sweep.'):]}={v}" for k, v in row.items() if k.startswith("sweep.")]
        sets.append(f'model.closure="{row["requested_closure"].replace("_", "-")}"')
        rc, out, err = solve(exe, case, sets)
        if rc == 2 and "contradicts" in err:
            sets = [s for s in sets if not s.startswith("geometry.pitch")]
            sets.append(f"geometry.pitch={row['case.geometry.pitch_m']}")
            rc, out, err = solve(exe, case, sets)
        if rc not in (0, 1) or not out:
            print(f"FAIL row {sets}: solve exit {rc}: {err.strip()}")
            bad += 1
            continue
        flat = {}
        flatten(json.loads(out), "", flat)
        for key, want in flat.items():
            if key == "solver.seconds":
                continue
            got = row.get(key)
            if isinstance(want, (int, float)) and not isinstance(want, bool):
                ok = got not in (None, "") and abs(float(got) - want) <= 1e-12 * max(1.0, abs(want))
            else:
                ok = got == (want if isinstance(want, str) else json.dumps(want))
            if not ok:
                print(f"FAIL {sets} {key}: csv {got!r} solve {want!r}")
                bad += 1
    best = {}
    for row in rows:
        q = float(row["discharge_m3_s"])
        cl = row["requested_closure"]
        if cl not in best or q > best[cl][0]:
            best[cl] = (q, {k: row[k] for k in row if k.startswith("sweep.")})
    for cl, (q, at) in best.items():
        print(f"largest discharge, {cl}: {q:.6g} m^3/s at {at}")
    checked = len(rows[::step])
    print(f"{'PASS' if bad == 0 else 'FAIL'}: {checked} of {len(rows)} rows re-solved, {bad} mismatches")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
