#!/usr/bin/env bash
# granular against Debian's LAMMPS (apt-get install lammps) on the conservative model, in one run
# on this machine: N = 32000, phi = 0.10 and 0.40, 1 thread vs 1 rank and 2 threads vs 2 ranks.
# Prints atom-steps/s for both and their ratio, the median of ROUNDS (default 3) interleaved
# rounds. Usage: bench/lammps/compare.sh PATH/TO/granular
set -euo pipefail
granular=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
bash "$here/tabulate_shell.sh" shell.table 100000
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
lammps_rate() {  # phi ranks -> atom-steps/s of the timed run: timesteps/s of the last
  # Performance line (this LAMMPS version prints no katom-step/s) times N = 4 * 20^3
  mpirun --oversubscribe -np "$2" lmp -in "$here/in.shell" -var phi "$1" -log none -screen lammps.out >/dev/null 2>&1
  grep Performance lammps.out | tail -1 | awk '{for (i = 1; i <= NF; i++) if ($(i) ~ /timesteps\/s/) print $(i-1) * 32000}'
}
# Rounds: our side (one bench md round, every configuration once) and then LAMMPS's four runs,
# three times over; each ratio is the median of its three within-round ratios, so that a slow
# phase of the machine falls on both sides of most of them.
rounds=${ROUNDS:-3}
for r in $(seq "$rounds"); do
  "$granular" bench md --sizes 32000 --repeats 1 -o "ours$r" >/dev/null 2>&1
  for phi in 0.10 0.40; do
    for w in 1 2; do
      ours=$(awk -F, -v p="$phi" -v t="$w" '$1 == p && $3 == "conservative" && $4 == t {print $5}' "ours$r/md.csv")
      echo "$phi $w $ours $(lammps_rate "$phi" "$w")" >>rates.txt
    done
  done
done
printf "%-6s %-8s %14s %14s %8s  %s\n" phi workers granular lammps ratio "(each round's ratio)"
for phi in 0.10 0.40; do
  for w in 1 2; do
    awk -v p="$phi" -v t="$w" '$1 == p && $2 == t {print $3, $4, $3 / $4}' rates.txt | sort -k3 -g |
      awk -v p="$phi" -v t="$w" '{a[NR] = $1; b[NR] = $2; r[NR] = $3; all = all sprintf(" %.2f", $3)}
        END {m = int((NR + 1) / 2); printf "%-6s %-8s %14.3g %14.3g %8.2f  (%s )\n", p, t, a[m], b[m], r[m], all}'
  done
done
