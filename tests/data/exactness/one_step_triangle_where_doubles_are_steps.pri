# A free triangle one grid step tall and 24588 steps long, 8.9e6 from the origin, where the doubles are as coarse as
# the grid (reduced from the placed fuzz's seed 1 scene 132): the build failed "the two sites of the Voronoi edge ...
# disagree whether it lies in free space" (an internal error), its inner node moved 0.5 steps onto a wall.
boundary -8365516.0934101902 -8891719.7187609319 -8365516.0933643915 -8891719.7187609319 -8365516.0933788605 -8891719.71876093
