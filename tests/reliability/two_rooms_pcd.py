#!/usr/bin/python3
"""Writes the reliability tests' world: two rooms, 4 x 3 x 2 m, joined by a 1 m door, as the
occupied voxel centres (0.1 m) of an ASCII PCD.   two_rooms_pcd.py OUT.pcd"""
import sys

pts = []


def add(x, y, z):
    pts.append(((x + 0.5) * 0.1, (y + 0.5) * 0.1, (z + 0.5) * 0.1))


for x in range(-1, 41):
    for y in range(-1, 31):
        add(x, y, -1)
        add(x, y, 20)
for z in range(20):
    for x in range(-1, 41):
        add(x, -1, z)
        add(x, 30, z)
    for y in range(30):
        add(-1, y, z)
        add(40, y, z)
        if y < 10 or y >= 20:
            add(20, y, z)
with open(sys.argv[1], "w") as f:
    f.write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n" % (len(pts), len(pts)))
    for p in pts:
        f.write("%.2f %.2f %.2f\n" % p)
