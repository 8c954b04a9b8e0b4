#!/usr/bin/env python3
"""Medians of the output of scripts/wall_time.c: wall_time_stats.py TIMES.txt NAME1 NAME2 ..."""
import statistics
import sys

wall, cpu = {}, {}
for line in open(sys.argv[1]):
    b, w, c = line.split()
    wall.setdefault(int(b), []).append(float(w) / 1000)
    cpu.setdefault(int(b), []).append(float(c) / 1000)
names = sys.argv[2:]
medians = []
for b in sorted(wall):
    v = sorted(wall[b])
    q = statistics.quantiles(v, n=4)
    medians.append(statistics.median(v))
    name = names[b] if b < len(names) else str(b)
    print(f"{name}: {len(v)} runs, wall median {medians[-1]:.2f} ms (p25 {q[0]:.2f}, "
          f"p75 {q[2]:.2f}, min {v[0]:.2f}), CPU median {statistics.median(cpu[b]):.2f} ms")
for m in medians[1:]:
    print(f"ratio to the first: {m / medians[0]:.3f}")
