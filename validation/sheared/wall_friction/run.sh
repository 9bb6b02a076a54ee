#!/bin/bash
# The direction of the DEM's wall friction: the zero-gravity campaign cases rerun with the per-wall
# friction magnitude and axial components in summary.json (friction_magnitude, friction_axial,
# friction_axial_along_motion), one seed, everything else as validation/campaign/<case>/case.toml.
# Runs one DEM after another on one thread, skipping a case whose summary.json exists.
#
#   validation/sheared/wall_friction/run.sh SCREWFLOW [CASE ...]
#
# CASE is pd3_mu0.5, ... (default: the ten cases with screw friction and pd3_mu0). Each case directory
# gets summary.json, walls.csv, profiles.csv and run.txt (command with the executable's name only, commit,
# exit status, wall seconds, date); the maps (fields.csv) are not kept. The commit is $SCREWFLOW_COMMIT if
# set (the commit the executable was built from), else the working tree's HEAD when the runs start.
set -u
exe=${1:?usage: run.sh SCREWFLOW [CASE ...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../../.." && pwd)
cd "$top"
if [ $# -eq 0 ]; then
  set -- pd1_mu0.3 pd1_mu0.5 pd2_mu0.3 pd2_mu0.5 pd3_mu0 pd3_mu0.3 pd3_mu0.5 pd4_mu0.3 pd4_mu0.5 \
         pd5_mu0.3 pd5_mu0.5
fi
commit=${SCREWFLOW_COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}
for name in "$@"; do
  d=validation/sheared/wall_friction/$name
  [ -f "$d/summary.json" ] && continue
  mkdir -p "$d"
  start=$(date +%s)
  nice -n 5 "$exe" --threads 1 dem "validation/campaign/$name/case.toml" --out "$d" --quiet 2> "$d/dem.log"
  status=$?
  [ -s "$d/dem.log" ] || rm -f "$d/dem.log"
  rm -f "$d/fields.csv" "$d/checkpoint.bin"
  printf 'command: %s --threads 1 dem %s --out %s --quiet\ncommit: %s\nexit_status: %s\nwall_seconds: %s\ndate: %s\n' \
    "$(basename "$exe")" "validation/campaign/$name/case.toml" "$d" "$commit" "$status" \
    "$(( $(date +%s) - start ))" "$(date -u +%Y-%m-%dT%H:%M:%SZ)" > "$d/run.txt"
done
