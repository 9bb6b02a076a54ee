#!/bin/bash
# The paper-size conveyor: the campaign's case (validation/campaign/<name>/case.toml) with the paper's barrel
# and shaft, D_b = 38 d_p and D_s = 13 d_p (the reduced conveyor is 16 and 5.5 d_p; r_s / r_b is the same to
# 1 %), the same flights in d_p (thickness 1 d_p, clearance 0.1 d_p), fill 0.56, omega = 20 rad/s, zero
# gravity, 1 start-up and 2 averaged turns, with [dem] normal_stiffness_mg_over_d and seed set by the
# dataset's name. The damping keeps the paper's restitution 0.4855 and dt = t_c / 10, as the campaign.
# Runs one DEM after another on one thread, skipping a dataset whose summary.json exists, and continues an
# interrupted one from its checkpoint.bin (`dem --resume DIR`).
#
#   validation/paper_conveyor/run_series.sh SCREWFLOW [DATASET ...]
#
# DATASET is k<stiffness>/<campaign case>[/seed2]: k1e4/pd3_mu0.5, k1e5/pd1_mu0, k1e4/pd3_mu0.5/seed2, ...
# (default: the series in the order it is run). Each dataset directory gets case.toml, summary.json,
# profiles.csv, walls.csv, fields.csv, run.txt (command with the executable's name only, commit, exit
# status, wall seconds, date, peak resident memory max_rss_kb from /usr/bin/time -f %M) and dem.log if the
# run printed anything. A resumed run's wall_seconds adds the interrupted attempts' (which run.txt then
# lists), and its max_rss_kb is the largest of the attempts'. The commit is $SCREWFLOW_COMMIT if set (the
# commit the executable was built from), else the working tree's HEAD when the series starts.
# NICE (default 5) is the niceness of the runs.
set -u
exe=${1:?usage: run_series.sh SCREWFLOW [DATASET ...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
cd "$top"
if [ $# -eq 0 ]; then
  set -- k1e4/pd3_mu0.5 k1e5/pd1_mu0.5 k1e5/pd1_mu0 k1e4/pd5_mu0.5 k1e4/pd3_mu0.5/seed2
fi
commit=${SCREWFLOW_COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}
niceness=${NICE:-5}
# The value of "key: value" in a run.txt (empty if absent).
field() { sed -n "s|^$2: ||p" "$1" 2>/dev/null | head -n 1; }
for ds in "$@"; do
  d=validation/paper_conveyor/$ds
  k=$(echo "$ds" | sed -n 's|^k\(1e[0-9]\)/.*|\1|p')
  name=$(echo "$ds" | cut -d/ -f2)
  seed=1
  case "$ds" in */seed2) seed=2 ;; esac
  src=validation/campaign/$name/case.toml
  if [ -z "$k" ] || [ ! -f "$src" ]; then
    echo "run_series.sh: $ds: not k1eN/<case in validation/campaign>[/seed2]" >&2
    continue
  fi
  [ -f "$d/summary.json" ] && continue
  mkdir -p "$d"
  resume=()
  earlier_s=0
  earlier_rss=0
  attempts=""
  if [ -f "$d/checkpoint.bin" ]; then
    # Continue the interrupted run of the same case (its case.toml is kept as it was).
    resume=(--resume "$d")
    if [ -f "$d/run.txt" ]; then
      earlier_s=$(field "$d/run.txt" wall_seconds)
      earlier_rss=$(field "$d/run.txt" max_rss_kb)
      attempts=$(field "$d/run.txt" attempts)
      [ -n "$attempts" ] || attempts="$(field "$d/run.txt" exit_status) after ${earlier_s:-0} s"
    fi
  else
    sed -e "1s|.*|# Paper-conveyor dataset $ds: validation/campaign/$name/case.toml with D_b = 38 d_p, D_s = 13 d_p, k_n = $k m g / d_p, seed $seed (validation/paper_conveyor/run_series.sh)|" \
        -e "s|^barrel_diameter = .*|barrel_diameter = 0.038     # 38 d_p|" \
        -e "s|^shaft_diameter = .*|shaft_diameter = 0.013      # 13 d_p|" \
        -e "s|^normal_stiffness_mg_over_d = .*|normal_stiffness_mg_over_d = $k|" \
        -e "s|^seed = .*|seed = $seed|" "$src" > "$d/case.toml"
    # A failed earlier attempt without a checkpoint left files: start again.
    for f in profiles.csv walls.csv fields.csv; do [ -e "$d/$f" ] && resume=(--force); done
  fi
  start=$(date +%s)
  /usr/bin/time -f %M -o "$d/max_rss_kb.txt" \
    nice -n "$niceness" "$exe" --threads 1 dem "$d/case.toml" --out "$d" "${resume[@]}" --quiet 2> "$d/dem.log"
  status=$?
  wall=$(( $(date +%s) - start + ${earlier_s:-0} ))
  rss=$(grep -E '^[0-9]+$' "$d/max_rss_kb.txt" 2>/dev/null | tail -n 1)
  rm -f "$d/max_rss_kb.txt"
  [ -n "$rss" ] || rss=unknown
  if [ -n "${earlier_rss:-}" ] && [ "$earlier_rss" != 0 ] && [ "$earlier_rss" != unknown ] &&
     { [ "$rss" = unknown ] || [ "$earlier_rss" -gt "$rss" ]; }; then
    rss=$earlier_rss
  fi
  [ -s "$d/dem.log" ] || rm -f "$d/dem.log"
  {
    printf 'command: %s --threads 1 dem %s --out %s%s --quiet\n' "$(basename "$exe")" "$d/case.toml" "$d" \
      "${resume[*]:+ ${resume[*]}}"
    printf 'commit: %s\nexit_status: %s\nwall_seconds: %s\ndate: %s\nmax_rss_kb: %s\n' \
      "$commit" "$status" "$wall" "$(date -u +%Y-%m-%dT%H:%M:%SZ)" "$rss"
    [ -n "$attempts" ] && printf 'attempts: %s; %s\n' "$attempts" "$status after $(( $(date +%s) - start )) s"
  } > "$d/run.txt"
done
