#!/usr/bin/python3
"""Generates the plain node/edge XML of the built-in `town` (run once; outputs are checked in).

Usage: /usr/bin/python3 drive/scenarios/generate_town.py drive/scenarios
A 5 x 4 street grid (150 m x 130 m blocks) of two-way streets: one avenue each way with two
lanes per direction at 50 km/h, side streets with one lane at 40 km/h; traffic lights where
the avenues cross streets inside the town, priority junctions (avenue first) elsewhere, and
one curved street along the south edge, so routes turn left and right at lights and at
priority junctions and change lanes for their turns on the avenues.
"""
import math
import sys

COLS, ROWS = 5, 4
DX, DY = 150.0, 130.0
AVENUE_ROW, AVENUE_COL = 1, 2  # the east-west and the north-south avenue


def node_id(c, r):
    return f"j{c}{r}"


def main(folder):
    nodes, edges = [], []
    for r in range(ROWS):
        for c in range(COLS):
            inner = 0 < c < COLS - 1 and 0 < r < ROWS - 1
            on_avenue = r == AVENUE_ROW or c == AVENUE_COL
            lights = inner and on_avenue
            nodes.append((node_id(c, r), c * DX, r * DY, "traffic_light" if lights else "priority"))

    def add(a, b, lanes, speed, shape=None):
        for x, y in ((a, b), (b, a)):
            s = shape if (x, y) == (a, b) or shape is None else list(reversed(shape))
            edges.append((f"{x}_{y}", x, y, lanes, speed, s))

    for r in range(ROWS):
        for c in range(COLS - 1):
            avenue = r == AVENUE_ROW
            shape = None
            if r == 0 and c == 1:
                # A gentle bend south between j10 and j20 (radius about 140 m).
                shape = [(DX + t * DX, -18.0 * math.sin(math.pi * t)) for t in
                         [i / 12 for i in range(13)]]
            add(node_id(c, r), node_id(c + 1, r), 2 if avenue else 1, 13.89 if avenue else 11.11,
                shape)
    for c in range(COLS):
        for r in range(ROWS - 1):
            avenue = c == AVENUE_COL
            add(node_id(c, r), node_id(c, r + 1), 2 if avenue else 1, 13.89 if avenue else 11.11)

    with open(f"{folder}/town.nod.xml", "w") as f:
        f.write("<nodes>\n")
        for nid, x, y, kind in nodes:
            f.write(f'  <node id="{nid}" x="{x:.2f}" y="{y:.2f}" type="{kind}"/>\n')
        f.write("</nodes>\n")
    with open(f"{folder}/town.edg.xml", "w") as f:
        f.write("<edges>\n")
        for eid, a, b, lanes, speed, shape in edges:
            extra = ""
            if shape:
                extra = ' shape="' + " ".join(f"{x:.2f},{y:.2f}" for x, y in shape) + '"'
            f.write(f'  <edge id="{eid}" from="{a}" to="{b}" numLanes="{lanes}" '
                    f'speed="{speed:.2f}"{extra}/>\n')
        f.write("</edges>\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
