# Found by Exactness.FuzzedNearDegenerateScenes, seed 11, scene 2 (issues 13, 24).  Points 1e-6 off a wall: boost --tile 37
# left a seam point without a partner.  Cause: in tile (3, 6)'s window (points 3-6 and segment 3 of the normalized sites) Boost's
# diagram swaps the cells of points 3 and 4, two sites 6e6 grid steps apart seen from their two common circles of radius 6e12
# and 4e13: every vertex is right, but the lens between those vertices is given to point 3 and the hairpin parabola piece through
# the tile is missing.  The validator's flat tolerance (1e-9 of the radius, 4e4 grid steps there) could not see that point 4 is
# nearer along the lens by 0.22 grid steps (at radius 1.9e13); its tolerance now scales with how much the position error can move the distance
# difference (|u_s - u_a|), and the tile is recomputed by CGAL.
boundary -200 -200 200 -200 200 200 -200 200
segment -8.3315667782642961 -35.979425251962489 51.668433221735704 4.0205747480375109
point 45.013530981824324 -0.4160267452367421
point 46.548458438384067 0.60725922580308633
point 6.1561805022112068 -26.320927064978822
point 3.8631222395422036 -27.849631573424823
point 6.1187046325546408 -26.345910978083197
