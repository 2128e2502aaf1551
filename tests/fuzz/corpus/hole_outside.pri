# libFuzzer: a hole that reaches far outside its polygon
boundary 0 0 100 0 100 100 0 100
polygon 10 10 90 10 90 90 10 90
hole 20 20 80 20 8000 0 82 70
