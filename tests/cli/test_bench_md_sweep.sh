#!/usr/bin/env bash
# `bench md` at a size the engine sweeps (N >= Engine::kSweptStepsFrom = 65536): the tables that
# only such a size writes, swept against passes for every model and free cooling, and the pairs,
# and the two CPUs' ceiling (from N = 32000), with a row for each case and ratios that are
# numbers. Timings themselves are not checked (the
# benchmarks measure speed, the tests do not). Usage: test_bench_md_sweep.sh PATH/TO/granular
set -u
granular=$1
source "$(dirname "$0")/checks.sh"  # check, expect_exit; a fresh working directory

expect_exit 0 "bench md runs at a swept size" -- "$granular" bench md --sizes 600,65536 --repeats 1 -o bench_sweep
check "bench md writes md_sweep.csv and md_pairs.csv there" test -s bench_sweep/md_sweep.csv -a -s bench_sweep/md_pairs.csv
# Each density, model and thread count once at the largest N: the three timed models and
# cooling+books, each swept against passes; a ratio is a positive number.
check "md_sweep.csv holds every model on 1 and 2 threads at both densities" \
  awk -F, 'FNR > 1 { rows++; seen[$1 FS $3 FS $4]++; if (!($2 == 65536 && $5 + 0 > 0 && $6 + 0 > 0 && $7 + 0 >= $6 + 0)) bad++ }
           END { for (k in seen) if (seen[k] != 1) bad++
                 exit !(rows == 16 && length(seen) == 16 && bad == 0 &&
                        ("0.40" FS "cooling+books" FS "2") in seen && ("0.10" FS "full+books" FS "1") in seen) }' \
  bench_sweep/md_sweep.csv
check "md_pairs.csv holds the conservative model on 1 and 2 threads at both densities" \
  awk -F, 'FNR > 1 { rows++; if (!($2 == 65536 && $3 == "conservative" && $5 + 0 > 0)) bad++ }
           END { exit !(rows == 4 && bad == 0) }' bench_sweep/md_pairs.csv
check "md.csv holds 2 densities x 2 sizes x 3 models x 2 threads" \
  awk -F, 'FNR > 1 { rows++ } END { exit !(rows == 24) }' bench_sweep/md.csv
check "the printed table names free cooling" grep -q "cooling+books" out.txt
# From N = 32000 the two CPUs' ceiling (bench_md_ceiling.hpp): one row per density at 65536,
# positive rates, and both/one within its extremes.
check "md_ceiling.csv holds both densities at the swept size" \
  awk -F, 'FNR > 1 { rows++; if (!($2 == 65536 && $4 > 0 && $5 > 0 && $6 > 0 && $7 > 0 && $9 <= $8 && $8 <= $10 && $11 > 0)) bad++ }
           END { exit !(rows == 2 && bad == 0) }' bench_sweep/md_ceiling.csv

echo "bench md sweep: $failures failure(s)"
[ "$failures" -eq 0 ]
