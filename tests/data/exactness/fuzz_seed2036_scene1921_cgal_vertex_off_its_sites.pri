# Found by benchmarks/fuzz.sh (issue 13), seed 2036 scene 1921: a wall with points near it and a polygon with a nearly
# collinear run.  Boost's ECM is right; CGAL's diagram had a vertex of two nearly collinear walls and a point reported at a
# place 10^8 steps from each of them, which no circle of them touches near, and the canonical routine's search took one
# 2.6e19 steps away: --backend cgal wrote an ECM with a vertex at (-8.6e12, -8.9e12) and exit 0 (check: 5 failures).
# A single tile whose MA(F) has a vertex outside the sites' box now fails (an internal error), never writes it.
# Why: the diagram was right; the place was not.  CGAL's filtered circumcentre took it from an interval construction that
# was certain but 10^8 steps wide, its midpoint far from the vertex.  A wide interval is now a box (certain: the vertex is in it),
# and the hint is the one circle of the canonical routine's candidates in it: --backend cgal builds this scene right and
# equals Boost.
boundary -200 -200 200 -200 200 200 -200 200
segment -48.758460264190603 -70.884032040128801 11.241539735809397 -30.884032040128794
point -21.556918339603776 -52.749670757070916
point -26.810722652491325 -56.252205965662618
point -43.141161545346876 -67.139166227566321
point -8.7049092400622499 -44.181663690709904
point -22.419921986187028 -53.325006521459748
polygon -38.917901211472547 -43.969215712936879 -25.584567878139211 -43.969214621914936 -12.251234544805879 -43.969215770067365 -18.917901211472547 -63.315878087504174
rect -94.749071956098504 -54.952348968099059 -14.749071956098502 -44.952348968099059
polygon -14.748071956098503 -49.952348968099059 -14.747071956098502 -49.952347968099062 -14.748071956098503 -49.950348968099057
