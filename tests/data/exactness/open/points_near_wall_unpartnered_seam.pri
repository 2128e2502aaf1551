# Open (issues 13, 24): found by Exactness.FuzzedNearDegenerateScenes, seed 11, scene 2.  Points 1e-6 off a wall: boost --tile 37 leaves
# a seam point without a partner (every tile diagram passes validation); cgal --tile 37 and --tile 0 succeed.
# What is known: the point 1e-6 off the wall makes a parabola of focal distance about 2 grid steps; its
# piece between sites 6 and 7 is a hairpin whose ends lie 6e4 steps apart, 2e8 steps from the wall, and
# whose arc runs down one arm to the apex by the point and back up the other.  Tile (3, 6) finds it
# crossing the seam x = -109051904 on both arms (4 seam points); the tile across that seam emits none
# for this pair.  Not yet known: whether the neighbour's diagram ends the edge elsewhere and still
# passes the finality rule, or whether the crossings' t-range test misjudges the arms.
boundary -200 -200 200 -200 200 200 -200 200
segment -8.3315667782642961 -35.979425251962489 51.668433221735704 4.0205747480375109
point 45.013530981824324 -0.4160267452367421
point 46.548458438384067 0.60725922580308633
point 6.1561805022112068 -26.320927064978822
point 3.8631222395422036 -27.849631573424823
point 6.1187046325546408 -26.345910978083197
