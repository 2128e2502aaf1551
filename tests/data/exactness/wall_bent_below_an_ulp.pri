# Found by benchmarks/fuzz.sh, seed 102, scene 95 (issue 13); the 5 walls delta debugging kept of it: a star of walls snapped
# into a cluster one grid step (2^-21) wide; two walls meet at a bend of 1e-8 rad.  The ECM is right (Boost = CGAL);
# the checker's world doubles at 73 could not tell the two walls' closest points apart (a grid step is a third of an ulp).
boundary -200 -200 200 -200 200 200 -200 200
segment 57.832434957714725 -121.68155928506016 88.093943578347762 -8.7440715991740774
segment 72.963189268031243 -106.51679058196481 72.963189268031243 -23.908840302269432
segment 100.49334350148649 -92.742969675572368 45.433035034575994 -37.682661208661862
segment 90.128558205535199 -75.123245818924261 55.797820330527287 -55.30238506530997
segment 101.54323903719933 -72.870816697407008 44.383139498863159 -57.55481418682723
