# Found by benchmarks/fuzz.sh with the precision floor asserted (issue 13), seed 1009 scene 855: points two steps from a
# wall; pairs of vertices of the wall, a point and the boundary 0.01 apart (a near double root of the quadratic), which
# long double placed 2.8e-7 steps off (mean Held 1.55e-16 against a floor of 1.0e-16).
boundary -200 -200 200 -200 200 200 -200 200
segment 12.917551476275271 -113.12265739735525 72.917551476275264 -73.122657397355255
point 13.400415373364693 -112.80074813262897
point 71.110800988488052 -74.327156722546732
point 64.883318088674145 -78.478812989089334
point 63.286960719853525 -79.543050234969755
point 70.066234501789722 -75.023535380345621
