#!/usr/bin/env python3
"""Draws the maps of the navigation scenarios (config/scenarios/) into config/maps/.

Python 3 standard library only; the output is byte-identical on every run.
ROS map_server format (PGM + YAML), 0.05 m cells, walls 0.2 m (4 cells) thick
around the free space, unknown (205) outside. Map frame in metres; each map's
origin is chosen so the coordinates below are the scenario coordinates.

  corridor   free x 0 – 24, y −1.2 – 1.2 (a 24 m × 2.4 m corridor, centre line y = 0)
  crossroad  east–west corridor x 0 – 20, y −1.4 – 1.4 and north–south corridor
             x 8.6 – 11.4, y −9 – 9 (both 2.8 m wide), crossing at (10, 0)
  hall       free x 0 – 16, y 0 – 12, four 0.6 m square pillars centred at
             (5, 3.5), (11, 3.5), (5, 8.5), (11, 8.5)
  square     free x −6 – 6, y −6 – 6, walls only at the border (circle crossing)
  eth_open   free x 0 – 24, y 0 – 18, walls only at the border: the ETH (BIWI)
             scene translated by (+8.5, +4.0) m fits inside with 0.8 m to spare

Run from anywhere:  python3 scripts/draw_scenario_maps.py [output_dir]
"""

import os
import sys

RES = 0.05  # m per cell
WALL = 4  # cells (0.2 m)
MARGIN = 0.4  # m of image around the free space (the wall plus unknown)
FREE, OCC, UNKNOWN = 254, 0, 205  # map_saver convention


class Grid:
    """Cells of a map whose free space spans [x0, x1] × [y0, y1] metres."""

    def __init__(self, name, x0, y0, x1, y1):
        self.name = name
        self.ox, self.oy = x0 - MARGIN, y0 - MARGIN
        self.w = int(round((x1 - x0 + 2 * MARGIN) / RES))
        self.h = int(round((y1 - y0 + 2 * MARGIN) / RES))
        # row 0 = smallest y here; flipped when writing the image.
        self.v = [bytearray([UNKNOWN]) * self.w for _ in range(self.h)]

    def cx(self, x):
        return int(round((x - self.ox) / RES))

    def cy(self, y):
        return int(round((y - self.oy) / RES))

    def rect(self, x0, y0, x1, y1, value):
        """Cells whose centres lie in [x0, x1] × [y0, y1]."""
        for cy in range(max(self.cy(y0), 0), min(self.cy(y1), self.h)):
            row = self.v[cy]
            for cx in range(max(self.cx(x0), 0), min(self.cx(x1), self.w)):
                row[cx] = value

    def build_walls(self):
        """Every non-free cell within WALL cells (Chebyshev) of a free cell becomes a wall."""
        W, H = self.w, self.h
        near = [bytearray(W) for _ in range(H)]
        for cy in range(H):
            row, out = self.v[cy], near[cy]
            free = [cx for cx in range(W) if row[cx] == FREE]
            for fx in free:
                for cx in range(max(fx - WALL, 0), min(fx + WALL + 1, W)):
                    out[cx] = 1
        for cx in range(W):
            marks = [cy for cy in range(H) if near[cy][cx]]
            for my in marks:
                for cy in range(max(my - WALL, 0), min(my + WALL + 1, H)):
                    if self.v[cy][cx] != FREE:
                        self.v[cy][cx] = OCC

    def pgm(self):
        header = b"P5\n# carenav scenario map %s, scripts/draw_scenario_maps.py\n%d %d\n255\n" % (
            self.name.encode(), self.w, self.h)
        return header + b"".join(bytes(self.v[cy]) for cy in range(self.h - 1, -1, -1))

    def yaml(self):
        return (f"image: {self.name}.pgm\nmode: trinary\nresolution: {RES}\n"
                f"origin: [{self.ox:.2f}, {self.oy:.2f}, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n")


def corridor():
    g = Grid("corridor", 0.0, -1.2, 24.0, 1.2)
    g.rect(0.0, -1.2, 24.0, 1.2, FREE)
    g.build_walls()
    return g


def crossroad():
    g = Grid("crossroad", 0.0, -9.0, 20.0, 9.0)
    g.rect(0.0, -1.4, 20.0, 1.4, FREE)
    g.rect(8.6, -9.0, 11.4, 9.0, FREE)
    g.build_walls()
    return g


def hall():
    g = Grid("hall", 0.0, 0.0, 16.0, 12.0)
    g.rect(0.0, 0.0, 16.0, 12.0, FREE)
    g.build_walls()
    for x, y in ((5.0, 3.5), (11.0, 3.5), (5.0, 8.5), (11.0, 8.5)):
        g.rect(x - 0.3, y - 0.3, x + 0.3, y + 0.3, OCC)
    return g


def square():
    g = Grid("square", -6.0, -6.0, 6.0, 6.0)
    g.rect(-6.0, -6.0, 6.0, 6.0, FREE)
    g.build_walls()
    return g


def eth_open():
    g = Grid("eth_open", 0.0, 0.0, 24.0, 18.0)
    g.rect(0.0, 0.0, 24.0, 18.0, FREE)
    g.build_walls()
    return g


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "config", "maps")
    os.makedirs(out, exist_ok=True)
    for make in (corridor, crossroad, hall, square, eth_open):
        g = make()
        with open(os.path.join(out, g.name + ".pgm"), "wb") as f:
            f.write(g.pgm())
        with open(os.path.join(out, g.name + ".yaml"), "w", encoding="utf-8", newline="\n") as f:
            f.write(g.yaml())


if __name__ == "__main__":
    main()
