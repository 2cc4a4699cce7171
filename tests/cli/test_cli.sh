#!/usr/bin/env bash
# End-to-end checks of the `granular` command line: exit codes, nothing written on bad input, and
# a run killed with SIGKILL (or stopped with SIGINT) that resumes to bitwise the same files as an
# uninterrupted run. Usage: test_cli.sh PATH/TO/granular
set -u
granular=$1
source "$(dirname "$0")/checks.sh"  # check, expect_exit; a fresh working directory

cat > scene.toml <<'TOML'
version = 1
[system]
particles = 1200
volume_fraction = 0.15
seed = 5
[friction]
mu = 0.1
[heating]
xi = 0.3
[init]
relax_time = 0.5
[run]
time = 8.0
checkpoint_every = 0.25
[observe]
thermo_every = 0.05
sonine_every = 0.5
msd_every = 0.1
TOML

# Bad input: exit 2, a message naming field and value, and no run directory created.
sed 's/xi = 0.3/xi = -0.3/' scene.toml > bad.toml
expect_exit 2 "negative xi is rejected" -- "$granular" run bad.toml -o bad_run
check "the message names field, value and range" grep -q "\[heating\] xi = -0.3: must be a finite number >= 0" err.txt
check "nothing is created for a rejected scene" test ! -e bad_run
expect_exit 2 "an unreadable scene is rejected" -- "$granular" run missing.toml -o missing_run
check "nothing is created for an unreadable scene" test ! -e missing_run
# More particles than the process may allocate (ulimit -v 1 GB; 2e8 particles need over 20 GB):
# refused before anything is written, with exit 5 and what the run needs, not started to be
# killed by the kernel later; DSMC's 2e9 molecules (64 GB) likewise. An allocation that fails
# all the same (the SDE's 2e9 walkers) is exit 5 as well, not an abort.
sed 's/^particles = .*/particles = 200000000/' scene.toml > huge.toml
expect_exit 5 "a run too large to fit is refused" -- bash -c 'ulimit -v 1000000 && exec "$0" run huge.toml -o huge_run' "$granular"
check "the message names the field, the value and what it needs" grep -q "granular: out of memory: \[system\] particles = 200000000: the run needs at least" err.txt
check "nothing is created for a run that cannot fit" test ! -e huge_run
printf '[dsmc]\nparticles = 2000000000\n' | cat scene.toml - > huge_dsmc.toml
expect_exit 5 "a DSMC too large to fit is refused" -- bash -c 'ulimit -v 1000000 && exec "$0" dsmc huge_dsmc.toml -o huge_dsmc' "$granular"
check "the message names the field and the value" grep -q "granular: out of memory: \[dsmc\] particles = 2000000000: the run needs at least" err.txt
check "nothing is created for a DSMC that cannot fit" test ! -e huge_dsmc
expect_exit 5 "an allocation that fails is a clear error" -- bash -c 'ulimit -v 1000000 && exec "$0" sde --walkers 2000000000 -o huge_sde' "$granular"
check "the message says out of memory" grep -q "granular: out of memory: the job needs more" err.txt
mkdir foreign && echo keep > foreign/notes.txt
expect_exit 4 "a foreign output directory is refused" -- "$granular" run scene.toml -o foreign
check "the foreign directory is untouched" test "$(ls foreign)" = notes.txt
expect_exit 4 "validate refuses a directory that holds no run" -- "$granular" validate foreign -o foreign_report
check "the message names the directory and what is missing" grep -q "'foreign' is not a run directory (no scene.toml)" err.txt
check "no report is written" test ! -e foreign_report
expect_exit 2 "an unknown option is rejected" -- "$granular" run scene.toml --thread 2
# A configuration to start from that does not fit the scene is bad input too: refused before
# the run directory exists.
printf '2\nProperties=species:S:1:pos:R:3:velo:R:3\nG 1 1 1 0 0 0\nG 3 3 3 0 0 0\n' > two.xyz
sed 's/relax_time = 0.5/from = "two.xyz"/' scene.toml > from_two.toml
expect_exit 2 "a start configuration of the wrong size is rejected" -- "$granular" run from_two.toml -o from_two_run
check "the message names the file, its line and the mismatch" grep -q 'from = "two.xyz": two.xyz:1: holds 2 particles but \[system\] particles = 1200' err.txt
check "nothing is created for a rejected start" test ! -e from_two_run
# A frame of one run starts another: its first thermo row is the frame's state (T, the energies).
sed -e 's/time = 8.0/time = 1.0/' -e 's/^msd_every = 0.1$/msd_every = 0.1\ntrajectory = { every = 1.0 }/' scene.toml > framed.toml
expect_exit 0 "a run writes its frames" -- "$granular" run framed.toml -o framed_run
printf '%s\n' "$(sed -e 's/relax_time = 0.5/from = "framed_run\/frames\/frame_0000002000.xyz"/' -e 's/time = 8.0/time = 0.1/' scene.toml)" > from_frame.toml
expect_exit 0 "a scene starts from a frame" -- "$granular" run from_frame.toml -o from_frame_run
row_then=$(grep '^1,' framed_run/thermo.csv | cut -d, -f2-5)
row_now=$(sed -n 2p from_frame_run/thermo.csv | cut -d, -f2-5)
check "its first thermo row is the frame's state" test -n "$row_then" -a "$row_then" = "$row_now"
expect_exit 2 "a benchmark's particle number is checked" -- "$granular" bench md --sizes 4000,0 -o bad_bench
check "the message names option, value and range" grep -q -- "--sizes = '4000,0': 0 is not a particle number (whole numbers from 100 to 1e8)" err.txt
check "nothing is created for a rejected benchmark" test ! -e bad_bench
expect_exit 2 "a benchmark's skin is checked" -- "$granular" bench md --skin fast -o bad_bench
check "the message names option, value and what is allowed" grep -q -- "--skin = 'fast': must be a skin in (0, 2\] or 'auto'" err.txt
# bench md on two small sizes writes both tables; below the one-thread bound `granular run` takes
# one thread at every N, so the cost at its threads must be md.csv's one-thread cost, row for row
# (2 densities x 2 sizes x 3 models). With the adaptive skin, as `granular run` takes it.
expect_exit 0 "bench md runs on small sizes" -- "$granular" bench md --sizes 600,1200 --repeats 1 --skin auto -o bench_md
check "bench md writes md.csv and md_run_cost.csv" test -s bench_md/md.csv -a -s bench_md/md_run_cost.csv
check "below the bound the cost at run's threads is the one-thread cost" \
  awk -F, 'NR == FNR { if (FNR > 1 && $4 == 1) cost[$1 FS $2 FS $3] = $NF; next }
           FNR > 1 { rows++; if ($4 != 1 || cost[$1 FS $2 FS $3] != $5) bad++ }
           END { exit !(rows == 12 && bad == 0) }' bench_md/md.csv bench_md/md_run_cost.csv
# The adaptive engines start from the skin each start settles on, not from 0.15: the denser gas,
# whose particles travel less between collisions, settles on the thinner skin (0.07 against 0.22
# at N = 600).
check "bench md --skin auto times settled skins, thinner at phi 0.40" \
  awk -F, 'FNR > 1 && $1 == "0.10" { thin[$2 FS $3] = $6 }
           FNR > 1 && $1 == "0.40" { rows++; if (!($6 < thin[$2 FS $3] && $6 != 0.15)) bad++ }
           END { exit !(rows == 12 && bad == 0) }' bench_md/md.csv
# The targets' tally agrees with md.csv: below N = 32000 only the cost target applies, over the
# six one-thread rows of the larger N, and it counts as met those within 1.25 of the smaller N's.
check "bench md tallies the cost target from md.csv's rows" \
  awk -F, 'NR == FNR { if (FNR > 1 && $2 == 1200 && $4 == 1) { rows++; met += ($NF <= 1.25) } next }
           FNR > 1 { targets++; if ($3 == rows && $6 == met && rows == 6) good++ }
           END { exit !(targets == 1 && good == 1) }' bench_md/md.csv bench_md/md_targets.csv
# An output path that cannot be created (as root, permissions do not stop us: a path through a
# regular file does): exit 4, a message naming the path, nothing else written.
echo data > plain_file
expect_exit 4 "an uncreatable output directory is a clear i/o error" -- "$granular" run scene.toml -o plain_file/run
check "the i/o message names the path" grep -q "plain_file/run" err.txt
check "the file in the way is untouched" test "$(cat plain_file)" = data

# The reduced model with the exact collision's D at T_s; a scene without heating has no T_s, and
# --diffusion is then refused before anything is written.
expect_exit 0 "predict gives D at T_s with --diffusion" -- "$granular" predict scene.toml --diffusion -o predicted
check "the summary holds D_s" grep -Eq '"D_s": 0\.[0-9]+' predicted/summary.json
sed '/^\[heating\]/,/^xi/d' scene.toml > unheated.toml
expect_exit 2 "--diffusion without heating is rejected" -- "$granular" predict unheated.toml --diffusion -o unpredicted
check "the message names the field and what is allowed" grep -q "\[heating\] xi = 0, must be > 0" err.txt
check "nothing is created for a rejected prediction" test ! -e unpredicted
# An explicit solver on a stiffness of 1e201 (k = 1e300, T0 = 1e-300): a numerical failure
# that names the solver and writes nothing, not NaN in prediction.csv.
expect_exit 3 "a solver that cannot go on is a numerical failure" -- "$granular" predict scene.toml --k 1e300 --T0 1e-300 --solver odeint-dopri5 -o stiff_predicted
check "the error names the solver" grep -q "numerical failure: odeint-dopri5" err.txt
check "nothing is created for a failed prediction" test ! -e stiff_predicted
# At mu >= 1 a pair stops inside the shell for good: the exact collision has no outcome, and
# predict, dsmc --rule frictional and the analogy e = sqrt(1 - mu) refuse it at once, naming the
# field and a way on (predict had integrated for minutes). MD itself runs such a scene.
sed 's/^mu = 0.1/mu = 1.5/' scene.toml > sticky.toml
expect_exit 2 "the exact collision's k at mu = 1.5 is refused" -- timeout 20 "$granular" predict sticky.toml -o sticky_predicted
check "the message names the field, the value and what is allowed" grep -q "\[friction\] mu = 1.5: the exact binary collision needs mu < 1" err.txt
check "nothing is created for the refused prediction" test ! -e sticky_predicted
expect_exit 0 "the heuristic k takes mu = 1.5" -- "$granular" predict sticky.toml --k-model heuristic -o sticky_heuristic
expect_exit 2 "so does --diffusion refuse it" -- timeout 20 "$granular" predict sticky.toml --k-model heuristic --diffusion -o sticky_diffusion
check "nothing is created for the refused diffusion" test ! -e sticky_diffusion
expect_exit 2 "the frictional DSMC refuses mu = 1.5" -- timeout 20 "$granular" dsmc sticky.toml --rule frictional -o sticky_dsmc
expect_exit 2 "and the analogy e = sqrt(1 - mu) too" -- "$granular" dsmc sticky.toml -o sticky_dsmc
check "naming [dsmc] restitution as the way on" grep -q "needs mu <= 1; set \[dsmc\] restitution" err.txt
check "nothing is created for the refused DSMC" test ! -e sticky_dsmc

# The README's first set-up command ends in `granular run` with no scene: the embedded default
# scene, into runs/default.
expect_exit 0 "the embedded default scene runs" -- "$granular" run
check "it writes a complete run to runs/default" grep -q '"status": "complete"' runs/default/summary.json
check "and names the OpenMP runtime it ran on, one alone" grep -Eq '"openmp_runtime": "lib(g)?omp"' runs/default/summary.json
check "and the vector kernels it ran" grep -Eq '"pair_rows": "(AVX-512, 8 lanes|AVX2, 4 lanes|portable)"' runs/default/summary.json
check "and the heating loop's form" grep -Eq '"heating_loop": "(AVX2, 4 lanes|compiler-vectorised)"' runs/default/summary.json
check "and prints the summary table" grep -q "final temperature T" out.txt

# The paper's N with every observable, a checkpoint and frames: the run's peak memory (its
# summary's, from getrusage) stays within 300 bytes a particle. One engine, the observers' MSD
# origins and the process hold about 200 at phi 0.10 (README, "Peak memory"); a second copy of
# the particle arrays (88 bytes a particle), as the relaxation's engine beside the production
# one and the checkpoint built in memory had each added, would pass it (the two had made 726).
cat > paper_n.toml <<'TOML'
version = 1
[system]
particles = 350000
volume_fraction = 0.10
[friction]
mu = 0.1
[heating]
xi = 0.4
[init]
relax_time = 0.05
[run]
time = 0.1
checkpoint_every = 0.05
[observe]
thermo_every = 0.05
sonine_every = 0.05
msd_every = 0.05
vdf = { from = 0.05, every = 0.05, bins = 50 }
tagged = { count = 5, every = 0.05 }
trajectory = { every = 0.05 }
TOML
expect_exit 0 "a run of the paper's N with every observable completes" -- "$granular" run paper_n.toml -o paper_n --threads 2
check "its peak memory is within 300 bytes a particle" awk -F': ' '/"peak_memory_bytes"/ { peak = $2 + 0 } END { print "peak bytes a particle: " peak / 350000; exit !(peak > 0 && peak / 350000 <= 300) }' paper_n/summary.json
check "and the table prints it" grep -q "peak memory .* bytes a particle" out.txt

# Reference: an uninterrupted run.
expect_exit 0 "the reference run completes" -- "$granular" run scene.toml -o straight --threads 2
expect_exit 0 "a complete run is recognised, not redone" -- "$granular" run scene.toml -o straight

# Without --threads a scene below 7000 particles takes one thread (a second one slows a step that
# short), unless OMP_NUM_THREADS says otherwise; the bits are those of two threads either way.
expect_exit 0 "a small scene runs without --threads" -- env -u OMP_NUM_THREADS "$granular" run scene.toml -o auto
check "a small scene takes one thread by default" grep -Eq '"threads": 1,?$' auto/summary.json
check "the banner says why" grep -q "one is faster below 7000 particles" err.txt
check "one thread gives the bits of two" cmp -s straight/thermo.csv auto/thermo.csv
expect_exit 0 "a small scene runs with OMP_NUM_THREADS=2" -- env OMP_NUM_THREADS=2 "$granular" run scene.toml -o omp2
check "OMP_NUM_THREADS is kept" grep -Eq '"threads": 2,?$' omp2/summary.json
# From 7000 particles, without --threads, the count follows the load (thread_choice.hpp): the
# summary says how, and a count the user gives is kept as it is. Only the wiring is checked here
# (which count wins depends on the machine's load, and a run this short closes no window);
# Reproducibility.ThreadsThatFollowTheLoadGiveIdenticalOutput checks the bits as the count changes.
sed -e 's/particles = 1200/particles = 7000/' -e 's/time = 8.0/time = 0.1/' scene.toml > large.toml
expect_exit 0 "a large scene runs without --threads" -- env -u OMP_NUM_THREADS "$granular" run large.toml -o follows
check "its summary tells how the threads followed the load" grep -q '"threads_followed_load"' follows/summary.json
check "the banner says so" grep -q "fewer while fewer run faster" err.txt
expect_exit 0 "a large scene runs with --threads 2" -- "$granular" run large.toml -o fixed --threads 2
check "a count the user gives does not follow the load" sh -c '! grep -q threads_followed_load fixed/summary.json'

# SIGKILL at a random moment after the first checkpoint, then resume. The delay stays under
# 0.05 s and the run lasts 8 time units: with 4 units and up to 0.4 s the run could finish first
# on a quiet machine (1200 particles step at ~5e7 atom-steps/s), and the test failed.
"$granular" run scene.toml -o killed --threads 2 >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 400); do [ -f killed/checkpoint.bin ] && break; sleep 0.01; done
sleep "0.0$((RANDOM % 5))"
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
check "the killed run left a checkpoint" test -f killed/checkpoint.bin
check "the killed run is not marked complete" test ! -f killed/summary.json
expect_exit 2 "rerunning an unfinished run points to --resume" -- "$granular" run scene.toml -o killed
check "the hint names --resume" grep -q -- "--resume killed" err.txt
# A checkpoint of an earlier format (its eighth byte) is refused, named, and left as it was.
cp -r killed old_format
printf '3' | dd of=old_format/checkpoint.bin bs=1 seek=7 conv=notrunc status=none
cp old_format/checkpoint.bin old_checkpoint.bin
expect_exit 4 "a checkpoint of an earlier format is refused" -- "$granular" run --resume old_format
check "the refusal names the format" grep -q "checkpoint of format 3; this build reads formats 4 to 5" err.txt
check "the refused checkpoint is untouched" cmp -s old_format/checkpoint.bin old_checkpoint.bin
# Format 4, the last before the relaxation's checkpoints, is still read: the same bytes less
# format 5's phase (8 bytes after the magic).
cp -r killed format4
{ head -c 7 killed/checkpoint.bin; printf '4'; tail -c +17 killed/checkpoint.bin; } > format4/checkpoint.bin
expect_exit 0 "the killed run resumes" -- "$granular" run --resume killed --threads 1
for f in thermo.csv sonine.csv msd.csv; do
  check "$f after SIGKILL + resume equals the uninterrupted run" cmp -s straight/$f killed/$f
done
expect_exit 0 "a checkpoint of format 4 resumes" -- "$granular" run --resume format4 --threads 1
check "to the uninterrupted run's thermo.csv" cmp -s straight/thermo.csv format4/thermo.csv
expect_exit 4 "--resume of a directory that holds no run is refused" -- "$granular" run --resume no_such_run
check "the message says it is not a run directory" grep -q "'no_such_run' is not a run directory (no scene.toml)" err.txt
expect_exit 0 "--resume of a complete run has nothing to do" -- "$granular" run --resume straight
check "and says so" grep -q "already holds a complete run; nothing to resume" out.txt

# SIGINT writes a checkpoint and exits 130 with a resume hint.
"$granular" run scene.toml -o interrupted >/dev/null 2>err.txt &
pid=$!
for _ in $(seq 1 400); do [ -f interrupted/checkpoint.bin ] && break; sleep 0.01; done
kill -INT "$pid"
wait "$pid"
code=$?
if [ "$code" -eq 130 ]; then
  echo "ok: SIGINT exits 130"
  check "SIGINT says how to resume" grep -q "granular run --resume interrupted" err.txt
  expect_exit 0 "the interrupted run resumes" -- "$granular" run --resume interrupted
  check "thermo.csv after SIGINT + resume equals the uninterrupted run" cmp -s straight/thermo.csv interrupted/thermo.csv
elif [ "$code" -eq 0 ]; then
  echo "ok: the run finished before SIGINT arrived (nothing to check)"
else
  echo "FAILED: SIGINT gave exit $code"; failures=$((failures + 1))
fi

# SIGINT during the relaxation checkpoints it too (the paper's takes minutes), and the resumed
# run ends in the files of one straight through. The signal goes once the relaxation's progress
# shows, so that it lands inside the relaxation (80000 steps of 1200 particles, about 2 s).
sed -e 's/relax_time = 0.5/relax_time = 40.0/' -e 's/time = 8.0/time = 0.5/' scene.toml > long_relax.toml
expect_exit 0 "a scene with a long relaxation runs" -- "$granular" run long_relax.toml -o relax_straight --threads 2
"$granular" run long_relax.toml -o relax_stopped --threads 2 >/dev/null 2>relax_err.txt &
pid=$!
for _ in $(seq 1 1000); do grep -q "relaxing:" relax_err.txt 2>/dev/null && break; sleep 0.01; done
# While it runs, its directory is its own: a second run, or a resume, is refused (a campaign
# started twice would otherwise run every run twice, side by side).
expect_exit 4 "a second run of a directory in use is refused" -- "$granular" run long_relax.toml -o relax_stopped
check "the message says the directory is in use" grep -q "'relax_stopped' is in use by another granular process" err.txt
expect_exit 4 "so is a resume of it" -- "$granular" run --resume relax_stopped
kill -INT "$pid"
wait "$pid"
code=$?
check "SIGINT during the relaxation exits 130" test "$code" -eq 130
check "it says the relaxation was stopped" grep -q "stopped during the relaxation at t = .* of 40" relax_err.txt
check "it left a checkpoint and no samples" sh -c 'test -f relax_stopped/checkpoint.bin && test ! -e relax_stopped/thermo.csv'
expect_exit 0 "the stopped relaxation resumes" -- "$granular" run --resume relax_stopped --threads 1
for f in thermo.csv sonine.csv msd.csv; do
  check "$f after a stopped relaxation equals the uninterrupted run" cmp -s relax_straight/$f relax_stopped/$f
done

# A campaign passes a stop on to its runs (here SIGTERM to the campaign alone, as a batch system
# sends it; a Ctrl-C reaches the runs itself), starts no more runs, exits 130, and the same
# command resumes it. Before, an interrupted run counted as failed and the next one started.
cat > stop_campaign.toml <<'TOML'
version = 1
name = "stop"
[[runs]]
scene = "long_relax.toml"
seeds = [1, 2]
[validate]
dsmc = false
TOML
"$granular" campaign stop_campaign.toml -o stopped_campaign --jobs 1 >campaign_out.txt 2>campaign_err.txt &
pid=$!
for _ in $(seq 1 1000); do grep -q "relaxing:" stopped_campaign/*.log 2>/dev/null && break; sleep 0.01; done
expect_exit 4 "the same campaign started twice is refused" -- "$granular" campaign stop_campaign.toml -o stopped_campaign --jobs 1
check "the message says the campaign directory is in use" grep -q "'stopped_campaign' is in use by another granular process" err.txt
kill -TERM "$pid"
wait "$pid"
code=$?
check "a stopped campaign exits 130" test "$code" -eq 130
check "its run was stopped, not failed" grep -q "long_relax_xi0.3_s1 stopped (checkpoint written)" campaign_out.txt
check "and no other run started" test ! -e stopped_campaign/long_relax_xi0.3_s2.log
check "it says how to resume" grep -q "the same command resumes it" campaign_err.txt
"$granular" campaign stop_campaign.toml -o stopped_campaign --jobs 1 >campaign_out.txt 2>&1
check "the same command resumes the campaign" grep -q "2 runs, 2 to do" campaign_out.txt
check "and completes both runs" sh -c 'test -f stopped_campaign/long_relax_xi0.3_s1/summary.json && test -f stopped_campaign/long_relax_xi0.3_s2/summary.json'

# The resolved scene reproduces the run.
expect_exit 0 "the resolved scene runs" -- "$granular" run straight/scene.toml -o again
check "running the resolved scene reproduces thermo.csv" cmp -s straight/thermo.csv again/thermo.csv

echo "cli: $failures failure(s)"
[ "$failures" -eq 0 ]
