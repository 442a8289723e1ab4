# The benchmark's plots (bench/run calls this):
#   gnuplot -e "datadir='DIR'; outdir='bench/results'" bench/plots.gp
# datadir holds the tables `bench/summarize.py RESULTS --plot-data DIR` writes from the JSON
# results: blocks separated by two blank lines, each opening with its title; counts.gp says how many.
load datadir.'/counts.gp'

set terminal pngcairo size 900,640 enhanced font 'DejaVu Sans,11'
set grid
# Dark2 (colour-blind safe), for the per-mesh and per-surface lines.
set linetype 1 lc rgb '#1b9e77' pt 7
set linetype 2 lc rgb '#d95f02' pt 5
set linetype 3 lc rgb '#7570b3' pt 9
set linetype 4 lc rgb '#e7298a' pt 11
set linetype 5 lc rgb '#66a61e' pt 13
set linetype 6 lc rgb '#e6ab02' pt 15
set linetype 7 lc rgb '#a6761d' pt 4
set linetype 8 lc rgb '#666666' pt 6
set key top left box opaque
set style data linespoints
set pointsize 1.2
set format x '%g'
set format y '%g'

# Fig. 8: one-thread time of the paper's workload against the step length, per mesh.
set output outdir.'/fig8.png'
set title 'Fig. 8: time against step length ({/Symbol d} = h/2, h/4, h/8, h/16)'
set logscale xy
set xlabel 'step length {/Symbol d} (meshes in [-1,1]^3)'
set ylabel 'time for 6000 paths of length 3^{1/2}, one thread (s)'
set key bottom left
plot for [i=0:fig8_blocks-1] datadir.'/fig8.dat' index i using 1:2 lw 2 title columnheader(1) noenhanced

# Fig. 13: convergence under refinement of the gap area and of delta_L (key: fitted order).
set key top left
set xlabel 'mean edge length h'
set output outdir.'/fig13_gap.png'
set title 'Fig. 13: gap area between {/Symbol g} (on M) and {/Symbol g}-hat (on M-hat), step h/16'
set ylabel 'gap area per path'
plot for [i=0:fig13_blocks-1] datadir.'/fig13.dat' index i using 1:2 lw 2 title columnheader(1) noenhanced
set output outdir.'/fig13_dl.png'
set title 'Fig. 13: {/Symbol D}L = |len({/Symbol g}) - len({/Symbol g}-hat)|, step h/16'
set ylabel 'mean {/Symbol D}L per path'
plot for [i=0:fig13_blocks-1] datadir.'/fig13.dat' index i using 1:3 lw 2 title columnheader(2) noenhanced

# Fig. 16: cumulative gap area to the true geodesic along the path, one panel per geodesic.
# Blocks per geodesic: png1 at h/2, h/4, h/8, h/16, each on M then on M-hat; straightest last.
unset logscale
set style data lines
set key top left
set terminal pngcairo size 1200,900 enhanced font 'DejaVu Sans,11'
set output outdir.'/fig16.png'
set xlabel 'arc length along the curve'
set ylabel 'cumulative gap area to the true geodesic'
cols = fig16_geodesics > 1 ? 2 : 1
rows = (fig16_geodesics + cols - 1) / cols
set multiplot layout rows, cols title 'Fig. 16: PNG1 (green, on M; dashed: on M-hat at h/16) against straightest (red), 600-face torus'
do for [g=0:fig16_geodesics-1] {
  f = sprintf('%s/fig16_%d.dat', datadir, g)
  set title fig16_titles[g + 1]
  plot f index 0 using 1:2 lw 2 lc rgb '#a1d99b' title columnheader(1), \
       f index 2 using 1:2 lw 2 lc rgb '#74c476' title columnheader(1), \
       f index 4 using 1:2 lw 2 lc rgb '#31a354' title columnheader(1), \
       f index 6 using 1:2 lw 2 lc rgb '#006d2c' title columnheader(1), \
       f index 7 using 1:2 lw 2 dt 2 lc rgb '#006d2c' title columnheader(1), \
       f index (fig16_curves - 1) using 1:2 lw 2 lc rgb '#de2d26' title columnheader(1)
}
unset multiplot

# The Pareto front: mean deviation from the true geodesic against one-thread time per path on the
# four Table 1 surfaces, one panel each. Blocks per surface (pareto.dat): fixed steps h/2 .. h/16,
# the automatic step at tolerances 1e-4h .. 1e-9h, adaptive, straightest; points labelled.
set terminal pngcairo size 1200,900 enhanced font 'DejaVu Sans,11'
set output outdir.'/pareto.png'
set logscale xy
set style data linespoints
set key top right box opaque
set xlabel 'time per path, one thread (us)'
set ylabel 'mean deviation from the true geodesic'
set format y '10^{%L}'
set multiplot layout 2, 2 title 'Deviation against time per path (the Pareto front), exact normals, length 3^{1/2}'
do for [s=0:pareto_surfaces-1] {
  b = s * pareto_families
  set title pareto_titles[s + 1]
  plot datadir.'/pareto.dat' index b using 1:2 lw 2 lt 1 title columnheader(1), \
       '' index b using 1:2:3 with labels offset char 0,0.9 font ',9' notitle, \
       '' index b + 1 using 1:2 lw 2 lt 2 title columnheader(1), \
       '' index b + 1 using 1:2:3 with labels offset char 0,-0.9 font ',9' notitle, \
       '' index b + 2 using 1:2 with points lt 3 ps 1.8 title columnheader(1), \
       '' index b + 3 using 1:2 with points lt 4 ps 1.8 title columnheader(1)
}
unset multiplot
