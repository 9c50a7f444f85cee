#!/usr/bin/env bash
# Regenerates the triaxial stress-path figure of docs/validation.md (thesis §4.4.2, Fig 4.16):
# runs examples/sph/triaxial.toml at dx = 6 mm, fixed cap, 50 kPa, to 5 % axial strain, with the
# free-surface detector (the default) and with Eq 4.8 on every particle (about 30 s of CPU each),
# and draws the stress paths of the boundary and of the centre particle in the meridian plane
# beside the Mohr-Coulomb line, and their Lode angles against the axial strain.
# Needs a built shearband (scripts/build.sh) and gnuplot. Usage: scripts/triaxial-figures.sh
# [WORK_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-$(mktemp -d)}"
figures=docs/figures/sph
mkdir -p "$work" "$figures"
build/bin/shearband sph examples/sph/triaxial.toml --set sph.spacing=0.006 \
  --set loading.axial_strain=0.05 -o "$work/triaxial"
build/bin/shearband sph examples/sph/triaxial.toml --set sph.spacing=0.006 \
  --set loading.axial_strain=0.05 --set sph.surface_detector=false -o "$work/everywhere"
cp "$work/triaxial/summary.json" "$figures/triaxial_50kPa_fixed_dx6mm_summary.json"

# Mohr-Coulomb on the compression meridian: q = 6 (p sin phi + c cos phi) / (3 - sin phi).
gnuplot <<EOF
set terminal pngcairo size 1200,500
set output '$figures/triaxial_50kPa_fixed_dx6mm_stress_path.png'
set datafile separator ','
set multiplot layout 1,2 title 'Triaxial, 50 kPa, fixed cap, dx = 6 mm (thesis 4.4.2, Fig 4.16)'
s = sin(30.5 * pi / 180)
line(p) = 6 * (p * s + 8.5 * cos(30.5 * pi / 180)) / (3 - s)
set xlabel 'p (kPa)'
set ylabel 'q (kPa)'
set grid
set key top left
set xrange [0:120]
set yrange [0:160]
plot '$work/triaxial/history.csv' using (column("boundary_p")/1e3):(column("boundary_q")/1e3) \
       with lines lw 2 title 'boundary', \
     '' using (column("centre_p")/1e3):(column("centre_q")/1e3) with lines lw 2 title 'centre particle', \
     '$work/everywhere/history.csv' using (column("centre_p")/1e3):(column("centre_q")/1e3) \
       with lines lw 1 title 'centre particle, Eq 4.8 on every particle', \
     line(x) with lines dt 2 lc rgb 'black' title 'Mohr-Coulomb, compression meridian'
set xlabel 'axial strain (%)'
set ylabel 'Lode angle (degrees, 60 = compression meridian)'
set autoscale x
set yrange [0:65]
set key bottom left
plot '$work/triaxial/history.csv' using (100*column("axial_strain")):(column("boundary_lode")) \
       with lines lw 2 title 'boundary', \
     '' using (100*column("axial_strain")):(column("centre_lode")) with lines lw 2 title 'centre particle', \
     '$work/everywhere/history.csv' using (100*column("axial_strain")):(column("centre_lode")) \
       with lines lw 1 title 'centre particle, Eq 4.8 on every particle'
unset multiplot
EOF
echo "wrote $figures/triaxial_50kPa_fixed_dx6mm_stress_path.png"
