# Found by the fuzzer (issue 13), seed 900 scene 8 at --tile 74, the 4 walls delta debugging kept of it: walls crossing at
# shallow angles.  Tile (1, 0)'s window held few sites, so it was cut to those near its core (the proven window), which
# leaves out the boundary below; its diagram then had a vertex of two nearly parallel walls and a point 1.4e12 steps
# below the box, on parabolas crossing the seam x = -126 at y = -5.5e6.  The bottom row owned all below its core, so
# the tile made seam points there that its neighbour did not ("has no partner").  Outer tiles now own up to the box.
boundary -200 -200 200 -200 200 200 -200 200
segment 28.285955642733597 -88.652106752658824 128.2859556427336 -88.653540417525903
segment 28.285955642733597 -88.650833276798323 128.2859556427336 -88.654803893386401
segment 28.285955642733597 -88.654678184651786 128.2859556427336 -88.650948985532935
segment 28.285955642733597 -88.653459095022995 128.2859556427336 -88.652158075161736
