#!/usr/bin/env python3
"""Speed of the same DEM case in LIGGGHTS 3.8 and in screwflow dem.

Both codes run the exported case from the same start (dem::plan_fill), with the same particles,
contact parameters, time step and steps: growth (100 t_c), settling (50 t_c), then the turns.
LIGGGHTS runs on 1 and 2 MPI ranks (domain split along the axis), screwflow dem on 1 and 2 OpenMP
threads. Printed: particle-steps per second over all steps (particles x steps / wall time of the
time-stepping; LIGGGHTS: the sum of its "Loop time" lines, so mesh import and setup are excluded),
and the ratio screwflow / LIGGGHTS at the same core count.

  validation/liggghts/bench.py [--screwflow BIN] [--case CASE.toml] [--set KEY=VALUE ...]
                               [--dumps-per-turn N] [--keep DIR]

Default case: validation/dem_frictionless/case.toml (D_b = 16 d_p, p/d = 1, about 2800 particles)
with a shortened schedule (--set operation.speed_rad_s=100, dem.turns_startup=0,
dem.turns_average=1) so that each run is some 4000 steps. The machine is shared: the figures
carry the noise of whatever else runs.
"""
import argparse
import json
import os
import shutil
import re
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def run(cmd, **kw):
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if p.returncode != 0:
        sys.stderr.write(p.stdout[-3000:])
        raise SystemExit(f"bench: failed ({p.returncode}): {' '.join(cmd)}")
    return p.stdout, time.time() - t0


def liggghts_rate(deck):
    loops = []
    with open(os.path.join(deck, "log.screwflow")) as f:
        for line in f:
            m = re.match(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", line)
            if m:
                loops.append((float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))))
    work = sum(s * a for _, _, s, a in loops)
    secs = sum(t for t, _, _, _ in loops)
    rot_work = sum(s * a for _, _, s, a in loops[-2:])
    rot_secs = sum(t for t, _, _, _ in loops[-2:])
    return work / secs, rot_work / rot_secs, sum(s for _, _, s, _ in loops), secs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--screwflow", default=os.environ.get("SCREWFLOW", os.path.join(ROOT, "build", "screwflow")))
    ap.add_argument("--case", default=os.path.relpath(os.path.join(ROOT, "validation", "dem_frictionless", "case.toml")))
    ap.add_argument("--set", action="append", default=None)
    ap.add_argument("--dumps-per-turn", type=int, default=4)
    ap.add_argument("--chord-tolerance", type=float, default=0.0,
                    help="mesh chord tolerance in m (0: the exporter's default, 0.01 d_p); the LIGGGHTS "
                         "cost grows with the number of triangles")
    ap.add_argument("--keep", default=None, help="keep the runs in this directory")
    a = ap.parse_args()
    sets = a.set if a.set is not None else [
        "operation.speed_rad_s=100", "dem.turns_startup=0", "dem.turns_average=1"]
    setargs = [x for s in sets for x in ("--set", s)]
    work = a.keep or tempfile.mkdtemp(prefix="screwflow_bench_")
    os.makedirs(work, exist_ok=True)
    try:
        bench(a, setargs, sets, work)
    finally:
        if not a.keep:  # the runs' scratch (decks, dumps, dem outputs) goes with the run
            shutil.rmtree(work, ignore_errors=True)


def bench(a, setargs, sets, work):
    """Exports the deck into work, runs LIGGGHTS on 1 and 2 ranks and screwflow dem on 1 and 2
    threads there, and prints the table and the ratios."""
    rows = []
    deck = os.path.join(work, "deck")
    out, _ = run([a.screwflow, "export-liggghts", a.case, *setargs, "--out", deck,
                  "--dumps-per-turn", str(a.dumps_per_turn), "--chord-tolerance", str(a.chord_tolerance)])
    meta = json.load(open(os.path.join(deck, "screwflow_export.json")))
    n = meta["particles"]
    total_steps = meta["average_start_step"] + meta["average_steps"]
    print(f"case {a.case} {' '.join(sets)}: {n} particles, {total_steps} steps, "
          f"dt {meta['time_step_s']:.4g} s, mesh {meta['mesh']['flight_triangles']} + "
          f"{meta['mesh']['shaft_triangles']} triangles (chord tolerance {meta['mesh']['chord_tolerance_m']:.3g} m)",
          flush=True)
    res = {}
    for ranks in (1, 2):
        _, wall = run([os.path.join(deck, "run.sh"), str(ranks)])
        rate, rot_rate, steps, secs = liggghts_rate(deck)
        assert steps == total_steps, (steps, total_steps)
        res[("liggghts", ranks)] = rate
        rows.append(("LIGGGHTS 3.8", f"{ranks} rank(s)", rate, rate / ranks, rot_rate, secs, wall))
        print(f"  liggghts {ranks} rank(s): {rate:.4g} particle-steps/s", flush=True)
    for threads in (1, 2):
        d = os.path.join(work, f"dem{threads}")
        _, wall = run([a.screwflow, "dem", a.case, *setargs, "--out", d, "--threads", str(threads),
                       "--quiet", "--checkpoint-every", "0"])
        s = json.load(open(os.path.join(d, "summary.json")))
        assert s["particles"] == n, (s["particles"], n)
        assert s["steps"] == total_steps, (s["steps"], total_steps)
        rate = s["particles"] * s["steps"] / s["wall_seconds"]
        res[("screwflow", threads)] = rate
        rows.append(("screwflow dem", f"{threads} thread(s)", rate, rate / threads,
                     s["particle_steps_per_second"], s["wall_seconds"], wall))
        print(f"  screwflow {threads} thread(s): {rate:.4g} particle-steps/s", flush=True)
    print()
    print("| code | parallel | particle-steps/s | per core | code's own figure | stepping s | wall s |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.4g} | {r[3]:.4g} | {r[4]:.4g} | {r[5]:.2f} | {r[6]:.1f} |")
    print()
    for k in (1, 2):
        print(f"ratio screwflow / LIGGGHTS at {k} core(s): "
              f"{res[('screwflow', k)] / res[('liggghts', k)]:.3g}")
    print("(code's own figure: LIGGGHTS over the rotating phases only; screwflow dem's "
          "summary.json particle_steps_per_second)")


if __name__ == "__main__":
    main()
