#!/bin/bash
# The stiffness series: the campaign's conveyor at screw friction 0.5, zero gravity, p/d = 1, 3, 5, with
# k_n = 1e5 m g / d_p and 1e6 m g / d_p (seeds 1 and 2), everything else as the campaign
# (validation/campaign/<name>/case.toml with [dem] normal_stiffness_mg_over_d changed; the damping keeps
# the paper's restitution 0.4855, so gamma_n grows as sqrt(k_n), and dt = t_c / 10 shrinks as 1/sqrt(k_n)).
# Runs one DEM after another on one thread, skipping a dataset whose summary.json exists.
#
#   validation/stiffness/run_series.sh SCREWFLOW [DATASET ...]
#
# DATASET is k1e5/pd3_mu0.5, k1e5/pd3_mu0.5/seed2, k1e6/pd1_mu0.5, ... (default: the whole series in the
# order it was run). Each dataset directory gets case.toml, summary.json, profiles.csv, walls.csv, run.txt
# (command with the executable's name only, commit, exit status, wall seconds, date) and dem.log if the
# run printed anything. The commit is $SCREWFLOW_COMMIT if set (the commit the executable was built from),
# else the working tree's HEAD when the series starts.
set -u
exe=${1:?usage: run_series.sh SCREWFLOW [DATASET ...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
cd "$top"
if [ $# -eq 0 ]; then
  set -- k1e5/pd1_mu0.5 k1e5/pd3_mu0.5 k1e5/pd5_mu0.5 \
         k1e5/pd1_mu0.5/seed2 k1e5/pd3_mu0.5/seed2 k1e5/pd5_mu0.5/seed2 \
         k1e6/pd1_mu0.5 k1e6/pd3_mu0.5 k1e6/pd5_mu0.5 \
         k1e6/pd1_mu0.5/seed2 k1e6/pd3_mu0.5/seed2 k1e6/pd5_mu0.5/seed2
fi
commit=${SCREWFLOW_COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}
for ds in "$@"; do
  d=validation/stiffness/$ds
  k=$(echo "$ds" | sed -n 's|^k\(1e[0-9]\)/.*|\1|p')
  name=$(echo "$ds" | cut -d/ -f2)
  seed=1
  case "$ds" in */seed2) seed=2 ;; esac
  [ -f "$d/summary.json" ] && continue
  mkdir -p "$d"
  src=validation/campaign/$name/case.toml
  sed -e "1s|.*|# Stiffness series dataset $ds: validation/campaign/$name/case.toml with k_n = $k m g / d_p (validation/stiffness/run_series.sh)|" \
      -e "s|^normal_stiffness_mg_over_d = .*|normal_stiffness_mg_over_d = $k|" \
      -e "s|^seed = .*|seed = $seed|" "$src" > "$d/case.toml"
  start=$(date +%s)
  nice -n 10 "$exe" --threads 1 dem "$d/case.toml" --out "$d" --quiet 2> "$d/dem.log"
  status=$?
  [ -s "$d/dem.log" ] || rm -f "$d/dem.log"
  printf 'command: %s --threads 1 dem %s --out %s --quiet\ncommit: %s\nexit_status: %s\nwall_seconds: %s\ndate: %s\n' \
    "$(basename "$exe")" "$d/case.toml" "$d" "$commit" "$status" "$(( $(date +%s) - start ))" \
    "$(date -u +%Y-%m-%dT%H:%M:%SZ)" > "$d/run.txt"
done
