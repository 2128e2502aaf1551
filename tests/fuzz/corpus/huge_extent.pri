boundary 0 0 1e300 0 1e300 1 0 1
