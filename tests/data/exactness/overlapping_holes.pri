# Two overlapping holes of one polygon: their union is taken out
boundary 0 0 100 0 100 100 0 100
polygon 10 10 90 10 90 90 10 90
hole 20 20 60 20 60 60 20 60
hole 40 40 80 40 80 80 40 80
