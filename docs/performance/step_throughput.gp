# Throughput of one full two-phase step against N (docs/performance.md).
# gnuplot docs/performance/step_throughput.gp  (reads step_throughput.dat beside it)
set terminal pngcairo size 1000,500 font ",11"
set output "docs/performance/step_throughput.png"
set logscale xy
set xlabel "particles per phase"
set ylabel "particle updates per second"
set format y "10^{%L}"
set format x "10^{%L}"
set key outside right
set grid
set yrange [1e4:3e6]
set xrange [500:2e6]
dat = "docs/performance/step_throughput.dat"
# Solid: wall clock (best of the runs). Dotted: one thread per second of CPU time (the two
# differ when another process takes the core during a case).
plot dat index 0 using 2:4 with linespoints lw 2 pt 7 lc 1 title "2-D (velocity Verlet), 1 thread", \
     dat index 1 using 2:4 with linespoints lw 2 pt 5 lc 2 title "2-D (velocity Verlet), 2 threads", \
     dat index 2 using 2:4 with linespoints lw 2 pt 6 lc 3 title "3-D (midpoint), 1 thread", \
     dat index 3 using 2:4 with linespoints lw 2 pt 4 lc 4 title "3-D (midpoint), 2 threads", \
     dat index 0 using 2:8 with linespoints lw 1 pt 7 lc 1 dt 3 title "2-D, 1 thread, per CPU second", \
     dat index 2 using 2:8 with linespoints lw 1 pt 6 lc 3 dt 3 title "3-D, 1 thread, per CPU second", \
     1e6 with lines lc rgb "gray" dt 2 title "target (2-D, 2 threads)"
