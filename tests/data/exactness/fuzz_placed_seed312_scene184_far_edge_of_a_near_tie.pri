# Found by the placed fuzz, seed 312 scene 184 (a scene 0.5 units wide 2.6e6 from the origin: points 0.01 to 1.5 grid
# steps off a wall, a polygon's nearly collinear run).  No line can be left out.  With --tile 0.17385924611633902
# (3 x 3 tiles), tile (1, 1)'s window lacks the boundary, and Boost's diagram of it has the edge of wall 7 and point 18
# between two vertices of those sites and point 32, 8.6e14 and 1.7e15 steps out; the exact diagram's edge runs from
# that first vertex through the point's loop to the wall's end.  Point 32 is 0.011 steps nearer to the edge's midpoint
# (1.3e15 steps out) than its own two: below the long double test's tolerance, so the diagram was taken, the tile
# called final, and it lacked the seam point of sites 7 and 18 that tile (1, 0) has ('merge: ... has no partner', an
# internal error).  Validation now decides such a near tie on the bisector at 256 bits, and CGAL recomputes the tile.
boundary -2608138.827145122 9255.4785002121498 -2608138.3268307447 9255.4785002121498 -2608138.3268307447 9255.9788145894636 -2608138.827145122 9255.9788145894636
polygon -2608138.6004228964 9255.8042601396501 -2608138.5948638478 9255.8042601405832 -2608138.5893047992 9255.8042601393263 -2608138.5837457506 9255.8042601410543 -2608138.578186702 9255.80426013951 -2608138.5726276534 9255.8042601412035 -2608138.5670686048 9255.8042601392244 -2608138.5615095561 9255.804260141389 -2608138.5559505075 9255.8042601395991 -2608138.5754071777 9255.783058147761
segment -2608138.6332652271 9255.6516728569077 -2608138.5582180703 9255.7017042946391
point -2608138.611173552 9255.6664006402207
point -2608138.590795815 9255.679985799401
point -2608138.5612680437 9255.6996709791438
point -2608138.589493393 9255.6808540809434
point -2608138.5842891736 9255.6843235590131
