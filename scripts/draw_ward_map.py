#!/usr/bin/env python3
"""Draws the shipped hospital-ward map config/maps/ward.pgm + ward.yaml.

Python 3 standard library only; the output is byte-identical on every run.

Layout (map frame, metres; origin at the lower-left corner of the image):
  - main corridor, 2.4 m wide, along x at y in [8.8, 11.2], x in [0.4, 30.0];
  - cross corridor, 2.4 m wide, along y at x in [14.0, 16.4], y in [0.6, 19.4];
  - 12 patient rooms (6 north, 6 south of the main corridor), each with a
    1.0 m doorway onto the main corridor and a bed against its outer wall;
  - a day room / hall, 9.6 m x 8.0 m, at the east end: x in [30.0, 39.6],
    y in [6.0, 14.0], open to the corridor, with tables, a sofa, a bench and
    plants in it.
Walls are 0.2 m (4 cells) thick. Cells outside the building are unknown.

Run from anywhere:  python3 scripts/draw_ward_map.py [output_dir]
"""

import os
import sys

RES = 0.05  # m per cell
WIDTH_M, HEIGHT_M = 40.0, 20.0
W, H = int(round(WIDTH_M / RES)), int(round(HEIGHT_M / RES))
WALL = 4  # cells (0.2 m)

FREE, OCC, UNKNOWN = 254, 0, 205  # map_saver convention


def cells(x0, x1):
    """Cell index range [c0, c1) whose centres lie in [x0, x1] metres."""
    return int(round(x0 / RES)), int(round(x1 / RES))


class Grid:
    def __init__(self):
        # row 0 = smallest y here; flipped when writing the image.
        self.v = [bytearray([UNKNOWN]) * W for _ in range(H)]

    def rect(self, x0, y0, x1, y1, value):
        cx0, cx1 = cells(x0, x1)
        cy0, cy1 = cells(y0, y1)
        for cy in range(max(cy0, 0), min(cy1, H)):
            row = self.v[cy]
            for cx in range(max(cx0, 0), min(cx1, W)):
                row[cx] = value

    def disc(self, x, y, r, value):
        cx0, cx1 = cells(x - r, x + r)
        cy0, cy1 = cells(y - r, y + r)
        for cy in range(max(cy0 - 1, 0), min(cy1 + 1, H)):
            for cx in range(max(cx0 - 1, 0), min(cx1 + 1, W)):
                px, py = (cx + 0.5) * RES, (cy + 0.5) * RES
                if (px - x) ** 2 + (py - y) ** 2 <= r * r:
                    self.v[cy][cx] = value

    def build_walls(self):
        """Every non-free cell within WALL cells (Chebyshev) of a free cell becomes a wall."""
        near = [bytearray(W) for _ in range(H)]
        for cy in range(H):  # horizontal pass: free within +-WALL in the row
            row = self.v[cy]
            out = near[cy]
            last_free = -10 * W
            for cx in range(W):
                if row[cx] == FREE:
                    last_free = cx
                if cx - last_free <= WALL:
                    out[cx] = 1
            last_free = 10 * W
            for cx in range(W - 1, -1, -1):
                if row[cx] == FREE:
                    last_free = cx
                if last_free - cx <= WALL:
                    out[cx] = 1
        for cx in range(W):  # vertical pass over the horizontal result
            last = -10 * H
            col = [near[cy][cx] for cy in range(H)]
            hit = [0] * H
            for cy in range(H):
                if col[cy]:
                    last = cy
                if cy - last <= WALL:
                    hit[cy] = 1
            last = 10 * H
            for cy in range(H - 1, -1, -1):
                if col[cy]:
                    last = cy
                if last - cy <= WALL:
                    hit[cy] = 1
            for cy in range(H):
                if hit[cy] and self.v[cy][cx] != FREE:
                    self.v[cy][cx] = OCC

    def pgm(self):
        header = b"P5\n# carenav hospital ward, scripts/draw_ward_map.py\n%d %d\n255\n" % (W, H)
        return header + b"".join(bytes(self.v[cy]) for cy in range(H - 1, -1, -1))


# Room blocks: x extents of the rooms west and east of the cross corridor.
ROOMS_X = [(0.4, 4.6), (4.8, 9.0), (9.2, 13.8), (16.6, 21.0), (21.2, 25.6), (25.8, 29.8)]
NORTH_Y = (11.4, 17.4)  # rooms north of the corridor
SOUTH_Y = (2.6, 8.6)    # rooms south of the corridor
DOOR = 1.0


def draw():
    g = Grid()
    # Free spaces first; walls grow around them.
    g.rect(0.4, 8.8, 30.0, 11.2, FREE)      # main corridor
    g.rect(14.0, 0.6, 16.4, 19.4, FREE)     # cross corridor
    g.rect(30.0, 6.0, 39.6, 14.0, FREE)     # hall / day room
    for x0, x1 in ROOMS_X:
        g.rect(x0, NORTH_Y[0], x1, NORTH_Y[1], FREE)
        g.rect(x0, SOUTH_Y[0], x1, SOUTH_Y[1], FREE)
    g.build_walls()
    # Doorways through the 0.2 m corridor walls, 0.4 m from each room's west wall.
    for x0, _ in ROOMS_X:
        g.rect(x0 + 0.4, 11.2, x0 + 0.4 + DOOR, 11.4, FREE)
        g.rect(x0 + 0.4, 8.6, x0 + 0.4 + DOOR, 8.8, FREE)
    # Beds (0.9 m x 2.0 m) against the outer wall of every room, at its east side.
    for _, x1 in ROOMS_X:
        g.rect(x1 - 1.4, NORTH_Y[1] - 2.0, x1 - 0.5, NORTH_Y[1], OCC)
        g.rect(x1 - 1.4, SOUTH_Y[0], x1 - 0.5, SOUTH_Y[0] + 2.0, OCC)
    # Hall furniture.
    g.rect(32.6, 7.0, 34.2, 7.8, OCC)       # table
    g.rect(36.0, 12.2, 37.6, 13.0, OCC)     # table
    g.disc(34.6, 11.4, 0.5, OCC)            # round table
    g.rect(38.8, 7.0, 39.6, 9.6, OCC)       # sofa against the east wall
    g.rect(31.6, 13.4, 33.4, 14.0, OCC)     # bench against the north wall
    g.disc(30.6, 13.4, 0.25, OCC)           # plant
    g.disc(30.6, 6.6, 0.25, OCC)            # plant
    g.disc(37.4, 9.0, 0.3, OCC)             # column
    return g


YAML = """image: ward.pgm
mode: trinary
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "config", "maps")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "ward.pgm"), "wb") as f:
        f.write(draw().pgm())
    with open(os.path.join(out, "ward.yaml"), "w", encoding="utf-8", newline="\n") as f:
        f.write(YAML)


if __name__ == "__main__":
    main()
