# Found by benchmarks/fuzz.sh (issue 13), seed 1001 scene 697 at --tile 16, the 4 walls delta debugging kept of it: walls crossing
# at shallow angles from one x.  Tile (7, 17)'s diagram had an edge of two walls 1e-5 rad apart from a vertex between them at
# their left ends to one 5.4e12 steps below the box, which the canonical routine placed on another circle of its three
# sites; the two ends lie on opposite sides of a wall, no bisector carries the piece, and the clipper followed the wrong
# one into the core: 'a node ... that no tile owns'.  The finality rule now grows such a window.
boundary -200 -200 200 -200 200 200 -200 200
segment -122.10741810968615 80.498868729314793 -22.107418109686151 80.500176190324723
segment -122.10741810968615 80.498901875584494 -22.107418109686151 80.500153044055025
segment -122.10741810968615 80.498864278212906 -22.107418109686151 80.500200641426602
segment -122.10741810968615 80.498831440811173 -22.107418109686151 80.500243478828338
