pri 1
boundary 0 0 10 0 10 10 0 10
polygon 1 1 4 1 4 4
hole 2 1.5 3 1.5 3 2
polyline 5 5 9 9 5 9
point 7 2
circle 7 7 1 5
rect 6 1 8 3
segment 0 5 10 5.0000001
