#!/usr/bin/python3
"""Generates the plain node/edge XML of the built-in tracks (run once; outputs are checked in).

Usage: /usr/bin/python3 drive/scenarios/generate_tracks.py drive/scenarios
Each track is a closed loop split into edges whose curved geometry is given by shape=.
"""
import math
import sys


def write(folder, name, nodes, edges):
    with open(f"{folder}/{name}.nod.xml", "w") as f:
        f.write("<nodes>\n")
        for nid, (x, y) in nodes:
            f.write(f'  <node id="{nid}" x="{x:.2f}" y="{y:.2f}" type="priority"/>\n')
        f.write("</nodes>\n")
    with open(f"{folder}/{name}.edg.xml", "w") as f:
        f.write("<edges>\n")
        for eid, a, b, lanes, speed, shape in edges:
            pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in shape)
            f.write(f'  <edge id="{eid}" from="{a}" to="{b}" numLanes="{lanes}" '
                    f'speed="{speed:.2f}" shape="{pts}"/>\n')
        f.write("</edges>\n")


def loop_edges(points, n_edges, prefix, lanes, speed, reverse_prefix=None):
    """Splits a closed polyline (counter-clockwise) into n_edges edges; optionally adds the
    opposite direction with reversed shapes (a two-way road)."""
    n = len(points)
    cut = [round(i * n / n_edges) for i in range(n_edges)] + [n]
    nodes = [(f"n{i}", points[cut[i]]) for i in range(n_edges)]
    edges = []
    for i in range(n_edges):
        seg = [points[j % n] for j in range(cut[i], cut[i + 1] + 1)]
        a, b = f"n{i}", f"n{(i + 1) % n_edges}"
        edges.append((f"{prefix}{i}", a, b, lanes, speed, seg))
        if reverse_prefix:
            edges.append((f"{reverse_prefix}{i}", b, a, lanes, speed, list(reversed(seg))))
    return nodes, edges


def oval():
    # Two 300 m straights joined by two half circles of radius 80 m, counter-clockwise.
    pts = []
    straight, r = 300.0, 80.0
    for i in range(0, 60):
        pts.append((i * straight / 60, 0.0))
    for i in range(0, 36):
        a = -math.pi / 2 + i * math.pi / 36
        pts.append((straight + r * math.cos(a), r + r * math.sin(a)))
    for i in range(0, 60):
        pts.append((straight - i * straight / 60, 2 * r))
    for i in range(0, 36):
        a = math.pi / 2 + i * math.pi / 36
        pts.append((r * math.cos(a), r + r * math.sin(a)))
    return loop_edges(pts, 4, "o", 2, 13.89)


def country():
    # A wobbly circle r(t) = R + sum a_k sin(k t + p_k): curves of radii from ~90 m to
    # straight-ish, turning both left and right; two-way, one lane each direction.
    R = 600.0
    harmonics = [(3, 50.0, 0.3), (7, 30.0, 1.1), (11, 12.0, 2.0)]
    pts = []
    m = 720
    for i in range(m):
        t = 2 * math.pi * i / m
        r = R + sum(a * math.sin(k * t + p) for k, a, p in harmonics)
        pts.append((r * math.cos(t), r * math.sin(t)))
    return loop_edges(pts, 8, "c", 1, 16.67, reverse_prefix="r")


def boulevard():
    # Rounded rectangle 600 m x 300 m, corner radius 60 m, three lanes, counter-clockwise.
    w, h, r = 600.0, 300.0, 60.0
    pts = []
    corners = [(w - r, r, -math.pi / 2), (w - r, h - r, 0.0), (r, h - r, math.pi / 2),
               (r, r, math.pi)]
    starts = [(r, 0.0), (w, r), (w - r, h), (0.0, h - r)]
    ends = [(w - r, 0.0), (w, h - r), (r, h), (0.0, r)]
    for (sx, sy), (ex, ey), (cx, cy, a0) in zip(starts, ends, corners):
        length = math.hypot(ex - sx, ey - sy)
        k = max(2, int(length / 10))
        for i in range(k):
            pts.append((sx + (ex - sx) * i / k, sy + (ey - sy) * i / k))
        for i in range(18):
            a = a0 + i * (math.pi / 2) / 18
            pts.append((cx + r * math.cos(a), cy + r * math.sin(a)))
    return loop_edges(pts, 6, "b", 3, 16.67)


if __name__ == "__main__":
    folder = sys.argv[1]
    for name, fn in [("oval", oval), ("country", country), ("boulevard", boulevard)]:
        nodes, edges = fn()
        write(folder, name, nodes, edges)
