#!/usr/bin/env bash
# bench/sweep/scaling.sh [BUILD_DIR] [ROUNDS]: does sweep throughput scale over 2 workers, and
# is what it loses ours or the machine's? One table, every row measured in the same window:
#   control   bench_spin (a register-only CPU loop) and `mmca sweep --jobs 1`, each alone and as
#             two independent processes at once (the work doubles; no shared state at all);
#   sweep     the 60000-run oscillator sweep with --jobs 1, --jobs 2, mpirun -np 1, -np 2 (with
#             mpirun's defaults, with --mca pml ob1, and with the recommended line of
#             docs/simulation.md), the same work, its output compared byte for byte with --jobs 1's.
# wall = the command's elapsed seconds (for a pair: until both ended); cpu = user + system of
# all its processes and threads; cpu/work = cpu against the one-worker run of the same work
# (1.00: the second worker costs nothing extra); scaling = throughput against one worker.
# fixed = the wall of the same command on a 2-run sweep (the least of 3): process start, the
# compile, MPI's launch and finalize, the output; net = scaling with every row's fixed cost
# taken off, work·(wall₁ − fixed₁)/(wall − fixed): what the workers give once started.
# ROUNDS (default 1) repeats the whole table (interleaved, so a load change hits every row).
# Smaller work for a busy machine: SWEEP_GRID="100 60" (6000 runs; default "250 240", 60000),
# SPIN_ITERATIONS (default 6e8, ~4 s of CPU). MPIRUN_RECOMMENDED: the options of the last row
# (default "--bind-to none --mca pml ob1").
#   mpi       then, per round, the MPI row on a long sweep (MPI_GRID, default "250 240", with
#             --horizon MPI_HORIZON, default 120 s: 4x the spec's 30 s, so Open MPI's start-up
#             is small against the work), --jobs 1 and mpirun -np 2 with the recommended line:
#             runs, work per run (the CPU seconds in runs of --jobs 1 over the runs), both
#             walls, the start-up apart (the least wall of 3 `mpirun -np 2` of a 1-point sweep),
#             scaling, net = (wall1 - fixed1) / (wall - start-up), and from --rank-times the
#             imbalance: max over ranks of the rank's CPU seconds in its share / their mean
#             (1.000: an even split; CPU time, so it holds under load, where walls do not) and
#             gather = rank 0's seconds from the last rank's end of share to the end of the
#             gather (the transfer of the other ranks' records; one machine's steady clock).
# IMBALANCE_ONLY=1: only the imbalance (and work per run) of the MPI row, no wall clock: what a
# loaded machine can still measure.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
rounds=${2:-1}
mmca=$build/bin/mmca
spin=$build/bin/bench_spin
for exe in "$mmca" "$spin"; do
  [[ ${IMBALANCE_ONLY:-0} == 1 && $exe == "$spin" ]] && continue  # not used then
  [[ -x $exe ]] || { echo "scaling.sh: $exe not built (cmake --build $build)" >&2; exit 2; }
done
tmp=$(mktemp -d /tmp/scaling.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
spin_n=${SPIN_ITERATIONS:-600000000}
read -r grid_c grid_k <<<"${SWEEP_GRID:-250 240}"
osc=$root/examples/simulation/oscillator.mmca
sweep=("$mmca" sweep "$osc" --axis "Swing.C=-0.3:1:$grid_c" --axis "Swing.K=0.5:4:$grid_k" -q)
tiny=("$mmca" sweep "$osc" --axis "Swing.C=-0.3:1:2" --axis "Swing.K=0.5:4:1" -q)
mpi=(env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe)
read -r -a recommended <<<"${MPIRUN_RECOMMENDED:---bind-to none --mca pml ob1}"
have_mpi=$(command -v mpirun >/dev/null && echo 1 || echo 0)
read -r mpi_c mpi_k <<<"${MPI_GRID:-250 240}"
mpi_h=${MPI_HORIZON:-120}
long=("$mmca" sweep "$osc" --axis "Swing.C=-0.3:1:$mpi_c" --axis "Swing.K=0.5:4:$mpi_k"
  --horizon "$mpi_h" -q)
one=("$mmca" sweep "$osc" --axis "Swing.C=0.2:0.2:1" --axis "Swing.K=1:1:1" -q)

now() { date +%s.%N; }
sub() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.3f", a - b}'; }
# cpu seconds of one command (GNU time: user + system of it and its children) into file $1
timed() { local f=$1; shift; /usr/bin/time -f "%U %S" -o "$f" "$@" >/dev/null; }
cpu_of() { awk '{s += $1 + $2} END {printf "%.2f", s}' "$@"; }
# fixed PREFIX...: the least wall of 3 runs of the 2-run sweep behind PREFIX ("pair" for two
# independent processes at once)
fixed() {
  local best=1e9 t0 t1 k
  for k in 1 2 3; do
    t0=$(now)
    if [[ $1 == pair ]]; then
      "${tiny[@]}" --jobs 1 -o "$tmp/f1.json" >/dev/null &
      "${tiny[@]}" --jobs 1 -o "$tmp/f2.json" >/dev/null &
      wait
    else
      "$@" "${tiny[@]}" -o "$tmp/f.json" >/dev/null
    fi
    t1=$(now)
    best=$(awk -v a="$best" -v b="$(sub "$t1" "$t0")" 'BEGIN {print (b < a ? b : a)}')
  done
  echo "$best"
}

# row LABEL WORK WALL CPU FIXED SAME: WORK = units of work (2 for a pair); against $bw $bc $bf,
# the one-worker row's wall, cpu and fixed cost
row() {
  awk -v l="$1" -v w="$2" -v wall="$3" -v cpu="$4" -v f="$5" -v same="$6" -v bw="$bw" -v bc="$bc" \
    -v bf="$bf" 'BEGIN {
      net = (f == "-" || wall - f <= 0) ? "-" : sprintf("%.2fx", w * (bw - bf) / (wall - f))
      printf "%-50s %7.2f %7.2f %8.3f %7.2fx %6s %6s %4s\n", l, wall, cpu, cpu / (w * bc),
        w * bw / wall, f, net, same
    }'
}

# imbalance PREFIX: "max/mean cpu_s0 cpu_s1 ... gather_s" of the --rank-times files PREFIX.*
imbalance() {
  cat "$1".* | awk '{for (i = 1; i < NF; i += 2) v[$i] = $(i + 1)
      cpu[v["rank"]] = v["cpu_s"]; end[v["rank"]] = v["share_end_s"]; g[v["rank"]] = v["gather_end_s"]
      n++} END {
      for (r = 0; r < n; ++r) {s += cpu[r]; if (cpu[r] > m) m = cpu[r]; if (end[r] > last) last = end[r]
        list = list sprintf(" %.2f", cpu[r])}
      printf "%.3f%s %.3f\n", m / (s / n), list, g[0] - last}'
}
# mpi_row: the MPI row of one round (see the head)
mpi_row() {
  local runs=$((mpi_c * mpi_k)) t0 t1 w1 f1 w2 su cpu1 per imb
  [[ ${IMBALANCE_ONLY:-0} == 1 ]] || {
    t0=$(now); "${long[@]}" --jobs 1 --rank-times "$tmp/j1t" -o "$tmp/long1.json" >/dev/null; t1=$(now)
    w1=$(sub "$t1" "$t0")
    cpu1=$(awk '{for (i = 1; i < NF; i += 2) if ($i == "cpu_s") print $(i + 1)}' "$tmp/j1t.0")
    per=$(awk -v c="$cpu1" -v n="$runs" 'BEGIN {printf "%.3f", 1000 * c / n}')
    f1=$(fixed env)
  }
  rm -f "$tmp"/rt.*
  t0=$(now)
  "${mpi[@]}" "${recommended[@]}" -np 2 "${long[@]}" --rank-times "$tmp/rt" -o "$tmp/long2.json" \
    >/dev/null
  t1=$(now)
  w2=$(sub "$t1" "$t0")
  read -r imb c0 c1 gather <<<"$(imbalance "$tmp/rt")"
  if [[ ${IMBALANCE_ONLY:-0} == 1 ]]; then
    per=$(awk -v a="$c0" -v b="$c1" -v n="$runs" 'BEGIN {printf "%.3f", 1000 * (a + b) / n}')
    echo "mpi row (imbalance only): $runs runs, --horizon $mpi_h; CPU in runs per run" \
      "$per ms (both ranks); rank CPU s $c0 $c1: imbalance $imb; gather $gather s"
    return
  fi
  su=1e9
  for k in 1 2 3; do
    t0=$(now); "${mpi[@]}" "${recommended[@]}" -np 2 "${one[@]}" -o "$tmp/one.json" >/dev/null; t1=$(now)
    su=$(awk -v a="$su" -v b="$(sub "$t1" "$t0")" 'BEGIN {print (b < a ? b : a)}')
  done
  same=$(cmp -s "$tmp/long1.json" "$tmp/long2.json" && echo yes || echo NO)
  awk -v n="$runs" -v h="$mpi_h" -v per="$per" -v w1="$w1" -v f1="$f1" -v w2="$w2" -v su="$su" \
    -v imb="$imb" -v c0="$c0" -v c1="$c1" -v g="$gather" -v same="$same" \
    -v rec="${recommended[*]}" 'BEGIN {
      printf "mpi row: %d runs (--horizon %s), work per run %s ms; --jobs 1 wall %.2f s (fixed %.2f);", n, h, per, w1, f1
      printf " mpirun -np 2 %s wall %.2f s, start-up %.2f s; scaling %.2fx, net %.2fx;", rec, w2, su, w1 / w2, (w1 - f1) / (w2 - su)
      printf " rank CPU in runs %s %s s, imbalance %s; gather %.3f s (%.1f %% of the wall); same %s\n", c0, c1, imb, g, 100 * g / w2, same
    }'
}

load=$(cut -d' ' -f1 /proc/loadavg)
if awk -v l="$load" 'BEGIN {exit !(l > 2.5)}'; then
  echo "scaling.sh: warning: load average $load > 2.5: the walls below are not a scaling figure" >&2
fi
echo "scaling.sh: oscillator sweep of $((grid_c * grid_k)) runs, bench_spin $spin_n; $(nproc) CPUs ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)); load average $(cut -d' ' -f1-3 /proc/loadavg) before; $(date -u +%H:%M:%S) UTC"
[[ ${IMBALANCE_ONLY:-0} == 1 ]] ||
  printf "%-50s %7s %7s %8s %8s %6s %6s %4s\n" configuration wall_s cpu_s cpu/work scaling fixed net same
for ((round = 1; round <= rounds; ++round)); do
  ((rounds == 1)) || echo "round $round"
  if [[ ${IMBALANCE_ONLY:-0} == 1 ]]; then
    ((have_mpi)) && mpi_row
    continue
  fi
  # control 1: the register-only loop, alone and two at once (no fixed cost to speak of)
  t0=$(now); timed "$tmp/s1" "$spin" "$spin_n"; t1=$(now)
  bw=$(sub "$t1" "$t0"); bc=$(cpu_of "$tmp/s1"); bf=0
  row "control: bench_spin x1" 1 "$bw" "$bc" - -
  t0=$(now)
  timed "$tmp/s2a" "$spin" "$spin_n" & timed "$tmp/s2b" "$spin" "$spin_n" & wait
  t1=$(now)
  row "control: bench_spin x2 (2 processes)" 2 "$(sub "$t1" "$t0")" \
    "$(cpu_of "$tmp/s2a" "$tmp/s2b")" - -
  # control 2: the sweep itself, one process alone and two independent ones at once
  t0=$(now); timed "$tmp/j1" "${sweep[@]}" --jobs 1 -o "$tmp/jobs1.json"; t1=$(now)
  bw=$(sub "$t1" "$t0"); bc=$(cpu_of "$tmp/j1"); bf=$(fixed env)
  t0=$(now)
  timed "$tmp/p2a" "${sweep[@]}" --jobs 1 -o "$tmp/pa.json" &
  timed "$tmp/p2b" "${sweep[@]}" --jobs 1 -o "$tmp/pb.json" &
  wait
  t1=$(now)
  same=$(cmp -s "$tmp/jobs1.json" "$tmp/pa.json" && cmp -s "$tmp/jobs1.json" "$tmp/pb.json" &&
    echo yes || echo NO)
  row "control: sweep --jobs 1 x2 (2 proc.)" 2 "$(sub "$t1" "$t0")" \
    "$(cpu_of "$tmp/p2a" "$tmp/p2b")" "$(fixed pair)" "$same"
  # the sweep over workers: the same runs
  row "sweep --jobs 1" 1 "$bw" "$bc" "$bf" yes
  t0=$(now); timed "$tmp/j2" "${sweep[@]}" --jobs 2 -o "$tmp/jobs2.json"; t1=$(now)
  same=$(cmp -s "$tmp/jobs1.json" "$tmp/jobs2.json" && echo yes || echo NO)
  row "sweep --jobs 2" 1 "$(sub "$t1" "$t0")" "$(cpu_of "$tmp/j2")" "$(fixed env)" "$same"
  if ((have_mpi)); then
    for cfg in "1" "2" "2 --mca pml ob1" "2 ${recommended[*]}"; do
      read -r -a args <<<"$cfg"
      np=${args[0]}
      opts=("${args[@]:1}")
      t0=$(now)
      timed "$tmp/n" "${mpi[@]}" "${opts[@]}" -np "$np" "${sweep[@]}" -o "$tmp/np.json"
      t1=$(now)
      same=$(cmp -s "$tmp/jobs1.json" "$tmp/np.json" && echo yes || echo NO)
      row "sweep mpirun -np $np${opts[*]:+ ${opts[*]}}" 1 "$(sub "$t1" "$t0")" \
        "$(cpu_of "$tmp/n")" "$(fixed "${mpi[@]}" "${opts[@]}" -np "$np")" "$same"
    done
    mpi_row
  fi
done
echo "load average $(cut -d' ' -f1-3 /proc/loadavg) after; $(date -u +%H:%M:%S) UTC"
