# Reduced from the placed fuzz's seed 103 scene 936 (a scene 0.11 units wide 1.6e6 from the origin), moved to the
# origin with its grid kept (--grid 2.3283064365386963e-10, 2^-32).  A point P 0.0067 steps and a point Q 0.029 steps
# from a wall, 2.6e7 steps apart: two circles tangent to the wall pass through both, of radius 5.4e15 and 4.4e16
# steps, and a tile's window (the boundary not in it) has both as vertices of the key {Q, wall, P}.  Their quadratic's
# leading coefficient, 7e-19 of its terms, was dropped as rounding noise, so both were placed at -C / B (4.8e15), one
# point; the loop piece of P and the wall between them was lost in that tile, and with --tile 0.010433854036382412
# tile (6, 2) had a seam point of it on y = -101419034 that tile (6, 3) did not ("merge: ... has no partner", an
# internal error).  The coefficient is now exact in integers (a wall and a point: (n.e)^2), and both roots are kept.
boundary -0.054915021210589998 -0.054915021173655987 0.054915021277643916 -0.054915021173655987 0.054915021277643916 0.054915021173655987 -0.054915021210589998 0.054915021173655987
segment 0.0053751899014571336 -0.016759304562583566 0.021849696274692576 -0.0057763000950217247
point 0.0059450824580622452 -0.016379376174882054
point 0.01100014003677785 -0.013009337708353996
