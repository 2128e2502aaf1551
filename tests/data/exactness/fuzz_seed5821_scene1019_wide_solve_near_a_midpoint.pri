# Found by the fuzz test's count of correctly rounded nodes, seed 5821 scene 1019: a node of a point and two walls of
# a polygon's nearly collinear run (turning by 7e-8 rad at their common end), 90.8 units (1.9e8 steps) above it, whose
# y was one ulp off.  Long double's solve of the walls' line and the point's circle was poorly conditioned and was
# solved again in __float128, whose error there grows as the inverse of the planes' sine squared (6.5e-12 steps, 2^-65
# of its size, where its bound said 2^-62 and the rounding step's second __float128 solve, the same bits, 2^-20 of
# that); the exact y lies 3.9e-12 steps from a midpoint of the doubles.  Such a node now goes on to MPFR.
boundary -200 -200 200 -200 200 200 -200 200
polygon 58.675323848832917 -69.002485063448489 65.341990515499589 -69.002483874828542 72.008657182166246 -69.002485053310735 78.675323848832917 -69.002484494746568 85.341990515499589 -69.002484852916552 92.008657182166246 -69.002484575211085 78.675323848832917 -83.777526686242993
segment -104.09110999476411 37.810973781320854 -4.0911099947641105 37.813141945890877
segment -104.09110999476411 37.813868978527942 -4.0911099947641105 37.810256748683791
rect -151.20571000738306 49.294255479415355 -71.205710007383075 59.294255479415355
polygon -71.204710007383071 54.294255479415355 -71.20371000738308 54.294256479415353 -71.204710007383071 54.296255479415358
