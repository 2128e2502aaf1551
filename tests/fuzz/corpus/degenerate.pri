polygon 0 0 0 0 0 0
segment 1 1 1 1
