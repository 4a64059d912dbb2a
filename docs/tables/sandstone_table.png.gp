set terminal pngcairo size 900,600 font ",11"
set output 'docs/tables/sandstone_table.png'
set datafile separator ','
set key top left
set grid
set xlabel 'g (m/s^2)'
set ylabel 'mass flow rate (kg/s)'
set title 'Sandstone simulant, Fig. 8 hopper, 10 mm square outlet (DEM: coarse-grained, see docs/tables.md)'
fit_w(x) = 0.16770152049103645*1.2732395447351628*1658.7140626936482*x**0.4735028469323544*(0.01-1.5*0.001)**2.5
plot 'docs/tables/sandstone_models.csv' every ::1 using 1:2 with lines lw 2 title 'Kirya eq 18 (Q L, mu = 0.6)', \
     'docs/tables/sandstone_models.csv' every ::1 using 1:3 with lines lw 2 dt 2 title 'Beverloo square, C = 0.58, k = 1.5', \
     [0.5:19.62] fit_w(x) with lines lw 1 dt 3 lc rgb 'black' title sprintf('Beverloo fitted to DEM: C = %.3f, n = %.3f', 0.16770152049103645, 0.4735028469323544), \
     'docs/tables/sandstone_table.csv' every ::1 using 1:2:3 with yerrorbars pt 7 ps 1.2 lc rgb 'red' title 'DEM sweep (mean, 95 % CI over seeds)'
