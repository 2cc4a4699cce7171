#!/usr/bin/env bash
# Writes the shell potential V0((R2-r)/(r-R1))^2 as a LAMMPS pair_style table, POINTS entries
# evenly spaced in r^2 from 1.001 to 1.1 (the peer settings of the MD-speed issue).
# Usage: tabulate_shell.sh OUT.table [POINTS=100000]
set -euo pipefail
out=$1
points=${2:-100000}
awk -v n="$points" 'BEGIN {
  V0 = 10; R1 = 1; R2 = 1.1; lo = 1.001; hi = 1.1
  printf "# shell potential V0 ((R2-r)/(r-R1))^2, V0 = 10, R1 = 1, R2 = 1.1\n\nSHELL\nN %d RSQ %.6f %.6f\n\n", n, lo, hi
  for (i = 1; i <= n; i++) {
    r = sqrt(lo * lo + (i - 1) * (hi * hi - lo * lo) / (n - 1))
    q = (R2 - r) / (r - R1); e = V0 * q * q
    f = 2 * V0 * (R2 - R1) * (R2 - r) / ((r - R1) ^ 3)
    printf "%d %.10f %.12e %.12e\n", i, r, e, f
  }
}' > "$out"
