# Found by benchmarks/fuzz.sh with the precision floor asserted (issue 13), seed 2017 scene 556: a star of walls crossing near
# (-83.15, 78.81).  A vertex of three walls there has clearance 0.47 grid steps; its exact x is -83.147858871709424025...,
# 0.4998 of a unit in the last place above a double, 2e-4 ulp from the midpoint: the position, stored in long double (11
# bits more than a double), rounds to the other double, one ulp off, which at that clearance is a Held imprecision of
# 7.4e-8 and makes the scene's mean 1.56 times the floor.  Fixed: the world coordinate is rounded from an exact
# sum of the solution (and from __float128 within the solve's error of a midpoint), and the stored position is made to
# convert to that double.
boundary -200 -200 200 -200 200 200 -200 200
segment -110.86252795609515 78.807028010625373 -55.433189914098151 78.807028010625373
segment -109.8048955865635 59.439557212737085 -56.49082228362979 98.174498808513661
segment -102.37660006085574 19.627048007271902 -63.919117809337564 137.98700801397885
segment -75.828752291339683 56.281133986304539 -90.466965578853618 101.33292203494621
segment -61.261676142075679 62.905785435796481 -105.03404172811761 94.708270585454258
