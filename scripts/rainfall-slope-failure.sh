#!/usr/bin/env bash
# The rainfall slope's failure (thesis §6.4.3; docs/validation.md, Rainfall slope), one run at a
# time under nice:
#   1. the ctest case (tests/sph/test_rainfall_slope.cpp, "the face fails ..."): the small slope of
#      examples/sph/rainfall-slope-failure.toml with and without rain, and the factors of safety
#      of the suction it measured (Bishop's simplified circles, and the infinite slope), left in
#      factor_of_safety.csv beside the run;
#   2. the example as shipped (10 s run-out) and its figures (suction contours, deviatoric strain);
#   3. the figures: docs/figures/rainfall-slope-factor-of-safety.png and the run's two, copied
#      to docs/figures/rainfall-slope-failure-{suction,strain}.png.
# Usage: scripts/rainfall-slope-failure.sh [build-dir]; OUT=dir keeps the run (default a
# temporary folder), FIGURES=dir (default docs/figures).
set -euo pipefail
build=${1:-build}
figures=${FIGURES:-docs/figures}
out=${OUT:-$(mktemp -d)}
mkdir -p "$figures" "$out"

nice -n 19 "$build/bin/test_sph" "rainfall-slope: the face fails*"
criterion="$build/test-temporary/shearband_test_sph_rainfall_small/factor_of_safety.csv"  # catch_main.cpp
failure=$(awk -F, 'NR == 2 { print $4 }' "$criterion")

nice -n 19 "$build/bin/shearband" sph examples/sph/rainfall-slope-failure.toml -o "$out/run"
cp "$out/run/suction_contours.png" "$figures/rainfall-slope-failure-suction.png"
cp "$out/run/deviatoric_strain.png" "$figures/rainfall-slope-failure-strain.png"

gnuplot <<PLOT
set datafile separator ','
set datafile missing NaN
set terminal pngcairo size 900,760 noenhanced
set output '$figures/rainfall-slope-factor-of-safety.png'
set multiplot layout 2,1 title "rainfall-slope-failure.toml: factor of safety of the suction the run measured\nBishop's simplified circles; infinite slope (Lu & Godt 2008), planes 0.3-0.71 m under the face"
set xlabel 'rain (s)'
set ylabel 'factor of safety'
set grid
set xrange [0:3000]
set arrow 1 from $failure, graph 0 to $failure, graph 1 nohead dt 2 lc rgb 'red'
set label 1 'SPH failure: first relaxation that does not settle' at $failure, 3.6 right offset -0.5,0 tc rgb 'red'
set yrange [0:4.8]
set key below maxrows 2
plot '$criterion' skip 1 using 1:2 with linespoints pt 7 lc rgb '#1f77b4' title 'rain, Bishop', \
     '' skip 1 using 1:3 with linespoints pt 5 lc rgb '#2ca02c' title 'no rain (control), Bishop', \
     '' skip 1 using 1:5 with linespoints pt 6 dt 2 lc rgb '#1f77b4' title 'rain, infinite slope', \
     '' skip 1 using 1:6 with linespoints pt 4 dt 2 lc rgb '#2ca02c' title 'no rain, infinite slope', \
     1 with lines lc rgb 'black' dt 3 title 'FS = 1'
set title 'the rain case near FS = 1'
set yrange [0.7:1.4]
set label 1 at $failure, 1.3
unset key
plot '$criterion' skip 1 using 1:2 with linespoints pt 7 lc rgb '#1f77b4', \
     '' skip 1 using 1:5 with linespoints pt 6 dt 2 lc rgb '#1f77b4', \
     1 with lines lc rgb 'black' dt 3
unset multiplot
PLOT
echo "figures in $figures; run in $out/run"
