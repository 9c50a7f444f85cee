#!/usr/bin/env bash
# SPH speed on the plane-strain biaxial test (examples/sph/biaxial.toml) at dx = 2 mm, shortened
# to 2 % axial strain (10 841 steps: long enough that the history row of every step of a short
# run and the checkpoints do not dominate), with artificial viscosity, artificial stress and
# kernel correction on: wall time with 1 and 2 threads (hyperfine, medians, the two commands run
# in turn), CPU time and instructions per step (perf stat), soil particle-steps per CPU second.
# On a machine shared with other jobs, run it at real-time priority (`chrt -f 10
# scripts/sph-speed.sh`, as root): OpenMP's spinning barrier then keeps both cores, and the
# figures are those of an idle machine. Then the step benchmark
# (bench/sph_step.cpp): a composed, switched-off term against an engine built without it.
# The README's SPH performance table comes from this script. Needs hyperfine and perf (neither
# is a dependency of the project).
#   scripts/sph-speed.sh [build folder] [runs]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-5}
out=$(mktemp -d)
scene="$build/bin/shearband sph examples/sph/biaxial.toml --set sph.spacing=0.002"
scene+=" --set loading.axial_strain=0.02 --set output.frames=1 --set output.plots=false"
scene+=" --set sph.artificial_stress=true"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load: $(cut -d' ' -f1-3 /proc/loadavg)"
hyperfine --runs "$runs" --warmup 1 --export-json "$out/threads.json" \
  "OMP_NUM_THREADS=1 $scene -o $out/one" \
  "OMP_NUM_THREADS=2 $scene -o $out/two"
python3 - "$out" <<'PY'
import json, statistics, sys
out = sys.argv[1]
results = json.load(open(f"{out}/threads.json"))["results"]
one, two = (statistics.median(r["times"]) for r in results)
print(f"wall median: 1 thread {one:.2f} s, 2 threads {two:.2f} s, speed-up {one / two:.2f}")
for name in ("one", "two"):
    s = json.load(open(f"{out}/{name}/summary.json"))
    steps = s["steps"] * s["particles"]
    print(f"{name}: {s['particles']} soil + {s['wall_particles']} wall particles, {s['steps']} steps,"
          f" cpu {s['cpu_time']:.2f} s, {steps / s['cpu_time']:.3g} soil particle-steps per CPU s")
PY
for threads in 1 2; do
  OMP_NUM_THREADS=$threads perf stat -x, -e instructions,task-clock \
    $scene -o "$out/perf$threads" 2> "$out/perf$threads.txt" > /dev/null
  echo "perf stat, $threads thread(s): $(grep -E 'instructions|task-clock' "$out/perf$threads.txt" | cut -d, -f1,3 | tr '\n' ' ')"
done
if [ -x "$build/bin/bench_sph_step" ]; then
  OMP_NUM_THREADS=1 "$build/bin/bench_sph_step" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true
fi
rm -rf "$out"
