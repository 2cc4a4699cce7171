# The cooling constant against phi (README, "The cooling constant from first principles").
set terminal pngcairo size 900,600 enhanced font ',11'
set output 'k_vs_phi.png'
set datafile separator ','
set grid
set logscale y
set xlabel 'volume fraction phi'
set ylabel 'cooling constant k  (dT/dt = -k T^{3/2})'
set key top left
plot 'k_vs_phi.csv' u 1:2 w lp pt 7 ps 1.5 t 'MD free cooling (N = 4000)', \
     '' u 1:3 w lp pt 5 t 'exact binary collision, chi_{CS}(phi), sigma = R_1', \
     '' u 1:4 w lp pt 9 dt 2 t 'paper heuristic (mu/3) omega/T_0^{1/2}'
