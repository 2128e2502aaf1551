# A dense circle: vertices of three nearly parallel edges far from them (long double could not place them)
boundary 0 0 100 0 100 100 0 100
circle 50 50 5 65536
