#!/usr/bin/env bash
# Run-out of the Bui et al. (2008) column against the particle spacing, one candidate cause at a
# time (docs/slopes.md, "Run-out against the particle spacing: flow rule, initial stress and
# kernel support (measured)"). Each variant is `examples/sph/column-collapse.toml` with a few
# `--set` overrides, run at each spacing (stop at rest, one last frame for the failure line),
# one run at a time on one thread under `nice -n 19`; then scripts/column-collapse-experiment.py
# gives the failure line (angle, foot) and the surface's RMS difference from the experiment, and
# one table row per run is written:
#
#   docs/figures/column-collapse-runout-study.csv
#   variant,dx_mm,runout_m,runout_ratio,final_height_m,failure_angle_deg,failure_foot_m,
#   surface_rms_m,x_10mm_m,x_20mm_m,x_40mm_m,stop,stop_time_s,steps,ejected,cpu_s
#
# x_10mm_m, x_20mm_m, x_40mm_m: where the final free surface (free_surface_profile.csv, the
# main deposit) last comes down through a height of 10, 20 and 40 mm, linear between column
# centres; the experiment's surface (docs/data/bui2008-experiment-surface.csv) gives 0.368,
# 0.314 and 0.227 m. x_20mm_m is the summary's `front_at_thickness` at its default thickness
# H0/5 (sph/analysis/collapse_measures.hpp, the same definition); it is recomputed here so that
# the 10 and 40 mm levels and runs kept from before the key existed come out of one path. The
# table's row "experiment" holds those, with the experiment's run-out (last digitised point
# 0.442 m minus the width) and its height at the wall (first point), and the failure line's fit
# of docs/validation.md (33.0 deg, foot 0.179 m).
#
# Usage: scripts/column-collapse-runout-study.sh [build-dir] [variant ...]
#   variants (default: all of them, in this order):
#     base        the example as shipped (psi = 0, K0 = nu/(1 - nu) = 0.429, h = 1.2 dx)
#     psi5        dilation angle 5 deg
#     psi10       dilation angle 10 deg
#     psi19.8     associated flow, psi = phi = 19.8 deg
#     psi-decay   dilation from 19.8 deg (associated) decaying to 0 as exp(-20 eps_p_eq), friction
#                 constant (mohr-coulomb-softening with friction and cohesion residual = peak)
#     k0-ka       K0 = Ka = (1 - sin phi)/(1 + sin phi) = 0.494 (at the yield surface)
#     k0-1        K0 = 1 (isotropic start, inside the yield surface)
#     settle      0.1 s damped stage with the gate in place before the release
#     h1.5        smoothing ratio h/dx = 1.5
#     courant0.1  Courant number 0.1 instead of 0.2
#     mu0.27      floor friction 0.27 (0.75 tan phi)
#     mu0.45      floor friction 0.45 (1.25 tan phi)
# SPACINGS="10 5 2.5" (mm; nothing finer than 2.5 mm on the shared machine) picks the spacings.
# OUT=dir keeps the runs (default /tmp/column-collapse-runout-study); a run whose summary.json is
# there already is not run again. TABLE=file changes the table's path.
# Cost (measured 2026-12-22, one thread of the shared 2-core machine at a load of about 5): the
# 36 runs of the twelve variants took 778 CPU s (2.5 mm: 675 s, 5 mm: 91 s, 10 mm: 13 s) and
# 20 min of wall time; one variant at the three spacings about 1 CPU min (h1.5 and courant0.1
# up to 1.7 min).
set -euo pipefail
build=${1:-build}
shift || true
shearband="$build/bin/shearband"
example=examples/sph/column-collapse.toml
out=${OUT:-/tmp/column-collapse-runout-study}
table=${TABLE:-docs/figures/column-collapse-runout-study.csv}
read -r -a spacings <<<"${SPACINGS:-10 5 2.5}"
mkdir -p "$out" "$(dirname "$table")"

declare -A sets=(
  [base]=""
  [psi5]="material.dilation_angle=5"
  [psi10]="material.dilation_angle=10"
  [psi19.8]="material.dilation_angle=19.8"
  [psi-decay]="material.model=mohr-coulomb-softening material.friction_angle_residual=19.8 material.cohesion_residual=0 material.softening_rate=20 material.dilation_angle=19.8 material.dilation_angle_residual=0"
  [k0-ka]="loading.earth_pressure_coefficient=0.4939"
  [k0-1]="loading.earth_pressure_coefficient=1.0"
  [settle]="loading.settle_duration=0.1"
  [h1.5]="sph.smoothing_ratio=1.5"
  [courant0.1]="sph.courant=0.1"
  [mu0.27]="floor.friction_coefficient=0.27"
  [mu0.45]="floor.friction_coefficient=0.45"
)
order=(base psi5 psi10 psi19.8 psi-decay k0-ka k0-1 settle h1.5 courant0.1 mu0.27 mu0.45)
variants=("$@")
[[ ${#variants[@]} -eq 0 ]] && variants=("${order[@]}")

for variant in "${variants[@]}"; do
  [[ -v "sets[$variant]" ]] || { echo "unknown variant '$variant' (known: ${order[*]})" >&2; exit 2; }
done

for variant in "${variants[@]}"; do
  for dx in "${spacings[@]}"; do
    name="$variant-dx$dx"
    [[ -f "$out/$name/summary.json" ]] && continue
    args=(--set "sph.spacing=$(python3 -c "print($dx/1000)")" --set output.frames=1 --set output.plots=false)
    for assignment in ${sets[$variant]}; do args+=(--set "$assignment"); done
    echo "$(date -u +%H:%M:%S) $name ${sets[$variant]}" >&2
    OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive nice -n 19 "$shearband" sph "$example" -o "$out/$name" \
      "${args[@]}" >"$out/$name.log" 2>&1 || echo "run $name failed: $out/$name.log" >&2
  done
done

# One row per finished run, the failure line from the experiment script.
runs=()
for variant in "${variants[@]}"; do
  for dx in "${spacings[@]}"; do
    [[ -f "$out/$variant-dx$dx/summary.json" ]] && runs+=("$out/$variant-dx$dx")
  done
done
python3 scripts/column-collapse-experiment.py "$out/experiment.csv" "${runs[@]}" >/dev/null
python3 - "$out/experiment.csv" "$table" "${variants[*]}" <<'PYTHON'
import csv, json, sys
from pathlib import Path
experiment, table, variants = sys.argv[1], Path(sys.argv[2]), sys.argv[3].split()
sets = {}
header = ("variant,dx_mm,runout_m,runout_ratio,final_height_m,failure_angle_deg,failure_foot_m,"
          "surface_rms_m,x_10mm_m,x_20mm_m,x_40mm_m,stop,stop_time_s,steps,ejected,cpu_s")
LEVELS = (0.010, 0.020, 0.040)


def level_crossing(profile, height):
    """x where a profile [(x, y)] last comes down through `height`, linear between points."""
    last = max((k for k, (_, y) in enumerate(profile) if y >= height), default=None)
    if last is None:
        return float("nan")
    if last + 1 == len(profile):
        return profile[last][0]
    (x0, y0), (x1, y1) = profile[last], profile[last + 1]
    return x0 + (x1 - x0) * (y0 - height) / (y0 - y1)


def read_profile(path):
    rows = [line for line in open(path).read().splitlines() if line and not line.startswith("#")]
    return [tuple(float(v) for v in row.split(",")) for row in rows[1:]]
rows = {}
if table.exists():  # keep the rows of variants not run this time
    for row in list(csv.reader(table.open()))[1:]:
        rows[(row[0], float(row[1] or 0))] = row
out = Path(experiment).parent
for line in list(csv.DictReader(open(experiment))):
    run = line["run"]
    variant, dx = run.rsplit("-dx", 1)
    s = json.load(open(out / run / "summary.json"))
    profile = read_profile(out / run / "free_surface_profile.csv")
    rows[(variant, float(dx))] = [
        variant, dx, f"{s['runout']:.4f}", f"{s['runout_ratio']:.3f}", f"{s['final_height']:.4f}",
        line["failure_angle_deg"], line["failure_foot_m"], line["surface_rms_m"],
        *(f"{level_crossing(profile, h):.4f}" for h in LEVELS), s["stop"],
        f"{s['stop_time']:.3f}", str(s["steps"]), str(s["ejected_particles"]), f"{s['cpu_time']:.1f}"]
surface = read_profile(Path("docs/data/bui2008-experiment-surface.csv"))
rows[("experiment", 0.0)] = ["experiment", "", "0.2423", "1.212", "0.0992", "33.0", "0.1789", "",
                             *(f"{level_crossing(surface, h):.4f}" for h in LEVELS),
                             "", "", "", "", ""]
known = "experiment base psi5 psi10 psi19.8 psi-decay k0-ka k0-1 settle h1.5 courant0.1 mu0.27 mu0.45".split()
rank = lambda v: known.index(v) if v in known else len(known)
ordered = sorted(rows.values(), key=lambda r: (rank(r[0]), r[0], -float(r[1] or 0)))
table.write_text(header + "\n" + "\n".join(",".join(r) for r in ordered) + "\n")
print(header)
print("\n".join(",".join(r) for r in ordered))
PYTHON
echo "table: $table; runs in $out" >&2
