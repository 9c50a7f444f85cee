#!/usr/bin/env bash
# Regenerates the biaxial figures of docs/validation.md (thesis §4.4.1, Fig 4.8a): runs
# examples/sph/biaxial.toml (dx = 2 mm, 50 kPa, 15 %) with a fixed and with a free cap, about
# 75 s of CPU each, and draws q against the axial strain for both caps and both area
# definitions beside the closed-form plane-strain strength and the thesis' plateau. The band
# patterns at 15 % are the runs' own deviatoric_strain.png. Needs a built shearband (scripts/
# build.sh) and gnuplot. Usage: scripts/biaxial-figures.sh [WORK_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-$(mktemp -d)}"
figures=docs/figures/sph
mkdir -p "$work" "$figures"
for cap in fixed free; do
  echo "biaxial, $cap cap -> $work/$cap"
  build/bin/shearband sph examples/sph/biaxial.toml --set "loading.cap=\"$cap\"" -o "$work/$cap"
  cp "$work/$cap/deviatoric_strain.png" "$figures/biaxial_50kPa_${cap}_dx2mm_strain.png"
  cp "$work/$cap/summary.json" "$figures/biaxial_50kPa_${cap}_dx2mm_summary.json"
done

# Closed form q = (2 sc sin phi + 2 c cos phi) / (1 - sin phi), phi = 30.5 deg, c = 8.5 kPa.
gnuplot <<EOF
set terminal pngcairo size 900,600
set output '$figures/biaxial_50kPa_fixed_dx2mm_stress.png'
set datafile separator ','
set key autotitle columnhead bottom right
set xlabel 'axial strain (%)'
set ylabel 'q (kPa)'
set title 'Biaxial, 50 kPa, dx = 2 mm (thesis 4.4.1, Fig 4.8a)'
set grid
s = sin(30.5 * pi / 180)
strength = (2 * 50 * s + 2 * 8.5 * cos(30.5 * pi / 180)) / (1 - s)
set yrange [0:160]
plot '$work/fixed/history.csv' using (100*column("axial_strain")):(column("deviatoric_stress")/1e3) \
       with lines lw 2 title 'fixed cap, reaction / (volume / height)', \
     '' using (100*column("axial_strain")):(column("contact_deviatoric_stress")/1e3) \
       with lines lw 1 title 'fixed cap, reaction / platen contact', \
     '$work/free/history.csv' using (100*column("axial_strain")):(column("deviatoric_stress")/1e3) \
       with lines lw 2 title 'free cap, reaction / (volume / height)', \
     '' using (100*column("axial_strain")):(column("contact_deviatoric_stress")/1e3) \
       with lines lw 1 title 'free cap, reaction / platen contact', \
     strength with lines dt 2 lc rgb 'black' title sprintf('closed form %.1f kPa', strength), \
     125 with lines dt 3 lc rgb 'gray40' title 'thesis plateau, about 125 kPa'
EOF
echo "wrote $figures/biaxial_50kPa_fixed_dx2mm_stress.png and the band patterns"
