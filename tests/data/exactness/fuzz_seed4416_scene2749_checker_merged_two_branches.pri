# Found by benchmarks/fuzz.sh (issue 13), seed 4416 scene 2749: three walls from nearly one point crossing at shallow
# angles (1e-7 rad).  Boost, CGAL and the tiled build agree; the checker failed vertex 6 (115 units below the walls):
# "degree 3 but 2 branches leave between its closest points".  Its closest points on two crossing pieces are 1e-7 world
# units apart, 8.7e-10 rad seen from the vertex: below the checker's fixed 1e-9 rad for one direction, though far above
# what world doubles blur (1e-16 rad there).  The most branches now count directions apart by more than the noise.
boundary -200 -200 200 -200 200 200 -200 200
segment -81.81728546643248 30.364299628112192 18.182714533567513 30.36345565031327
segment -81.81728546643248 30.364291271375301 18.182714533567513 30.363474007050161
segment -81.81728546643248 30.364281416543356 18.182714533567513 30.363493861882105
