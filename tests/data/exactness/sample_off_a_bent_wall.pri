# Found by benchmarks/fuzz.sh (issue 13), seed 138 scene 33, the 3 walls delta debugging kept of it: two snapped walls meet at a bend of 1e-8 rad,
# and the bisector between them is a line.  The ECM is right (Boost = CGAL); check took the side of the walls' closest
# points from its own sample of that line, whose place two nearly collinear walls leave ill-conditioned (2e-11 off).
boundary -200 -200 200 -200 200 200 -200 200
segment -84.892670882765913 45.209010390610608 15.52298093192821 72.115303201802689
segment -19.329046015880195 32.065132807472395 -50.040643934957501 85.259180784940909
segment -10.47143952150995 34.448751342297754 -58.898250429327746 82.87556225011555
