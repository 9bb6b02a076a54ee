#!/bin/sh
# DEM points between the campaign's whole p/d values, to locate the optimum pitch ratio to better than the
# campaign's grid allows (validation/sheared/optimum_pd.py reads them). Each case is the campaign's
# validation/campaign/pd2_mu<mu>/case.toml with only name and geometry.pitch_ratio changed; two replicas
# (seeds 1 and 2) per case.
#
#   sh validation/optimum/run_points.sh SCREWFLOW
set -eu
exe=${1:?usage: run_points.sh SCREWFLOW}
here=$(cd "$(dirname "$0")" && pwd)
campaign="$here/../campaign"
for point in 2.5:0 3.5:0 1.5:0.3 2.5:0.3 1.5:0.5 2.5:0.5; do
  pd=${point%%:*}
  mu=${point#*:}
  name="pd${pd}_mu${mu}"
  dir="$here/$name"
  mkdir -p "$dir"
  sed -e "s/^name = .*/name = \"$name\"/" \
      -e "s/^pitch_ratio = .*/pitch_ratio = $pd/" \
      -e "s/^# Validation campaign dataset .*/# Optimum-p\/d point $name: validation\/campaign\/pd2_mu$mu with this pitch ratio/" \
      "$campaign/pd2_mu$mu/case.toml" > "$dir/case.toml"
  [ -f "$dir/summary.json" ] && continue
  resume=""
  [ -d "$dir/replica_0" ] && resume="--resume $dir"
  start=$(date +%s)
  # shellcheck disable=SC2086
  "$exe" --threads 1 dem "$dir/case.toml" --out "$dir" --replicas 2 $resume --quiet
  end=$(date +%s)
  {
    echo "command: screwflow --threads 1 dem validation/optimum/$name/case.toml --out validation/optimum/$name --replicas 2 --quiet"
    echo "wall_seconds: $((end - start))"
    echo "commit: $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)"
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  } > "$dir/run.txt"
done
