pri 1
# The default scene of ./scripts/run.sh: a small game level, 200 x 120 world
# units (metres), with every kind of primitive of the .pri format.

boundary 0 0 200 0 200 120 0 120

# West wing: two rooms joined by a door (thin walls as polylines).
polyline 10 10 70 10 70 50 10 50 10 10
polyline 10 50 10 90 70 90 70 62
polyline 70 50 70 54
segment 40 50 40 70
segment 40 78 40 90

# A courtyard building: an obstacle with a free courtyard inside it.
polygon 100 20 160 20 160 80 100 80
hole 115 35 115 65 145 65 145 35

# Pillars along the main street, crates, a lamp post.
circle 90 100 3
circle 110 100 3
circle 130 100 3 16
circle 150 100 3 16
rect 170 30 180 40
rect 182 30 190 38
rect 175 45 185 55
point 95 60

# An L-shaped shed and a triangular rock.
polygon 170 70 195 70 195 110 185 110 185 80 170 80
polygon 20 100 35 98 27 112
