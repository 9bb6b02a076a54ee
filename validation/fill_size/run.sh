#!/bin/bash
# Fill and size at p/d 3, screw friction 0.5, k_n = 1e4 m g / d_p, zero gravity: the campaign's case
# validation/campaign/pd3_mu0.5/case.toml (D_b = 16 d_p, D_s = 5.5 d_p, fill 0.56) with
#   d24/pd3_mu0.5       D_b = 24 d_p, D_s = 8.25 d_p (r_s / r_b as the campaign), fill 0.56
#   fill0.53/pd3_mu0.5  the campaign's conveyor at fill 0.53 (material.solid_fraction and the DEM's target)
#   fill0.50/pd3_mu0.5  the same at fill 0.50
# everything else as the campaign (seed 1, 1 start-up and 2 averaged turns, dt = t_c / 10). Runs one DEM
# after another on one thread, skipping a dataset whose summary.json exists.
#
#   validation/fill_size/run.sh SCREWFLOW [DATASET ...]
#
# Each dataset directory gets case.toml, summary.json, profiles.csv, walls.csv, fields.csv and run.txt
# (command with the executable's base name, commit, exit status, wall seconds, date). The commit is
# $SCREWFLOW_COMMIT if set (the commit the executable was built from), else the working tree's HEAD.
set -u
exe=${1:?usage: run.sh SCREWFLOW [DATASET ...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
cd "$top"
[ $# -eq 0 ] && set -- d24/pd3_mu0.5 fill0.53/pd3_mu0.5 fill0.50/pd3_mu0.5
commit=${SCREWFLOW_COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}
src=validation/campaign/pd3_mu0.5/case.toml
for ds in "$@"; do
  d=validation/fill_size/$ds
  [ -f "$d/summary.json" ] && continue
  case "$ds" in
    d24/*) edit='s|^barrel_diameter = .*|barrel_diameter = 0.024     # 24 d_p|; s|^shaft_diameter = .*|shaft_diameter = 0.00825    # 8.25 d_p|' ;;
    fill0.53/*) edit='s|^solid_fraction = .*|solid_fraction = 0.53|; s|^solid_fraction_target = .*|solid_fraction_target = 0.53|' ;;
    fill0.50/*) edit='s|^solid_fraction = .*|solid_fraction = 0.50|; s|^solid_fraction_target = .*|solid_fraction_target = 0.50|' ;;
    *) echo "run.sh: unknown dataset $ds" >&2; exit 2 ;;
  esac
  mkdir -p "$d"
  sed -e "1s|.*|# Fill and size dataset $ds: $src changed by validation/fill_size/run.sh|" -e "$edit" "$src" > "$d/case.toml"
  start=$(date +%s)
  nice -n 5 "$exe" --threads 1 dem "$d/case.toml" --out "$d" --quiet 2> "$d/dem.log"
  status=$?
  [ -s "$d/dem.log" ] || rm -f "$d/dem.log"
  rm -f "$d/checkpoint.bin"
  printf 'command: %s --threads 1 dem %s --out %s --quiet\ncommit: %s\nexit_status: %s\nwall_seconds: %s\ndate: %s\n' \
    "$(basename "$exe")" "$d/case.toml" "$d" "$commit" "$status" "$(( $(date +%s) - start ))" \
    "$(date -u +%Y-%m-%dT%H:%M:%SZ)" > "$d/run.txt"
done
