# A hole inside another hole of one polygon: holes subtract (their union is taken out of the polygon)
boundary 0 0 100 0 100 100 0 100
polygon 10 10 90 10 90 90 10 90
hole 20 20 80 20 80 80 20 80
hole 30 30 70 30 70 70 30 70
