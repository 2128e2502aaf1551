# Found by benchmarks/fuzz.sh, seed 106, scene 79 (issue 13): four walls crossing at shallow angles.  After snapping,
# point P (site 14) ends two collinear horizontal pieces (sites 15, 17); on P's perpendicular, 104.6 units up, they and a
# nearly horizontal wall (site 23) meet at one point (one_point_of_key: exactly one).  Boost gives that 4-site vertex;
# CGAL gives two vertices, (14, 15, 23) and (14, 17, 23), which the canonical routine places 0.027 grid steps apart (the
# bisector of two lines 2.6e-5 rad apart is ill-conditioned), above the 1e-7 collapse threshold: a micro-piece of
# (14, 23) stayed.  Both pass check.  Fixed: an edge whose ends are a sliver apart collapses where their union key meets
# at one point, decided exactly.
boundary -200 -200 200 -200 200 200 -200 200
segment -83.800031641985584 -26.376103360843338 16.199968358014416 -26.373458227937476
segment -83.800031641985584 -26.376056535743253 16.199968358014416 -26.373495053037562
segment -83.800031641985584 -26.375132963218952 16.199968358014416 -26.374408625561863
segment -83.800031641985584 -26.374200238008601 16.199968358014416 -26.375331350772214
