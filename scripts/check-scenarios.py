#!/usr/bin/env python3
"""Quick check of the scenario files in config/scenarios/ with the plain controller.

Not the evaluation program (that is `carenav-eval scenarios`): this instantiates
each scenario once with every random value at its centre (uniform → midpoint,
uniform_int → rounded midpoint, normal → mean, choice → middle element), or with
`--draws N`, N times with values drawn by Python's random module (`--seed`),
merges it over its base configuration (mappings key by key, sequences replace),
runs `carenav --config <merged> --fast --quiet --summary <json>` and prints the
outcome, time to goal, minimum person distance and CPU time of each run.

`--geometry` instead checks, at every corner of the random ranges, that the start,
the goals, the crowd agents' starts and goals and the walkers' whole paths (offset
included) lie in free cells of the map with room for the body (robot footprint
0.3 m, people their radius).

Needs PyYAML. Usage:
  python3 scripts/check-scenarios.py [--carenav build/rt/carenav] [--data DIR]
      [--draws N] [--seed S] [--keep DIR] [--geometry] [scenario.yaml ...]
"""

import argparse
import copy
import itertools
import json
import math
import os
import random
import resource
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))


def instantiate(node, rng, data_dir):
    """Replaces every {uniform|uniform_int|normal|choice: ...} by a value; expands ${data}."""
    if isinstance(node, dict):
        if len(node) == 1:
            (k, v), = node.items()
            if k == "uniform":
                lo, hi = v
                return (lo + hi) / 2 if rng is None else rng.uniform(lo, hi)
            if k == "uniform_int":
                lo, hi = v
                return int(round((lo + hi) / 2)) if rng is None else rng.randint(lo, hi)
            if k == "normal":
                mean, sigma = v
                return mean if rng is None else rng.gauss(mean, sigma)
            if k == "choice":
                return v[len(v) // 2] if rng is None else rng.choice(v)
        return {k: instantiate(v, rng, data_dir) for k, v in node.items()}
    if isinstance(node, list):
        return [instantiate(v, rng, data_dir) for v in node]
    if isinstance(node, str):
        return node.replace("${data}", data_dir)
    return node


def absolutise(doc, base_dir):
    """Makes the file paths of a configuration absolute, relative to its own file."""
    def fix(p):
        return p if os.path.isabs(p) else os.path.normpath(os.path.join(base_dir, p))
    if isinstance(doc.get("map"), str):
        doc["map"] = fix(doc["map"])
    for r in (doc.get("people") or {}).get("replays") or []:
        if isinstance(r.get("file"), str):
            r["file"] = fix(r["file"])


def merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict) and k != "people":
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)  # sequences and `people` replace
    return out


def build(path, rng, data_dir):
    with open(path, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    meta = doc.pop("scenario")
    here = os.path.dirname(os.path.abspath(path))
    missing = [r for r in meta.get("requires") or [] if not os.path.exists(os.path.join(data_dir, r))]
    doc = instantiate(doc, rng, data_dir)
    absolutise(doc, here)
    base_path = os.path.normpath(os.path.join(here, meta["base"]))
    with open(base_path, encoding="utf-8") as f:
        base = yaml.safe_load(f)
    absolutise(base, os.path.dirname(base_path))
    return meta, missing, merge(base, doc)


def corners(node):
    """Every combination of the lo/hi ends of the random values in `node`."""
    found = []

    def walk(n):
        if isinstance(n, dict):
            if len(n) == 1 and next(iter(n)) in ("uniform", "uniform_int", "normal", "choice"):
                found.append(n)
            else:
                for v in n.values():
                    walk(v)
        elif isinstance(n, list):
            for v in n:
                walk(v)
    walk(node)
    ends = []
    for d in found:
        (k, v), = d.items()
        ends.append([v[0], v[1]] if k in ("uniform", "uniform_int") else
                    [v[0] - 2 * v[1], v[0] + 2 * v[1]] if k == "normal" else list(v))
    for combo in itertools.product(*ends) if ends else [()]:
        it = iter(combo)

        def fill(n):
            if isinstance(n, dict):
                if len(n) == 1 and next(iter(n)) in ("uniform", "uniform_int", "normal", "choice"):
                    return next(it)
                return {k: fill(v) for k, v in n.items()}
            if isinstance(n, list):
                return [fill(v) for v in n]
            return n
        yield fill(node)


class MapGrid:
    def __init__(self, yaml_path):
        with open(yaml_path, encoding="utf-8") as f:
            m = yaml.safe_load(f)
        with open(os.path.join(os.path.dirname(yaml_path), m["image"]), "rb") as f:
            data = f.read()
        fields, pos = [], 0
        while len(fields) < 4:  # P5, width, height, maxval; comments start with '#'
            while data[pos:pos + 1].isspace():
                pos += 1
            if data[pos:pos + 1] == b"#":
                pos = data.index(b"\n", pos) + 1
                continue
            end = pos
            while not data[end:end + 1].isspace():
                end += 1
            fields.append(data[pos:end])
            pos = end
        self.w, self.h = int(fields[1]), int(fields[2])
        pixels = data[pos + 1:]
        self.res, self.ox, self.oy = m["resolution"], m["origin"][0], m["origin"][1]
        # Row 0 of the image is the largest y; free = white above free_thresh.
        self.free = [[pixels[(self.h - 1 - cy) * self.w + cx] > 250 for cx in range(self.w)] for cy in range(self.h)]

    def clear(self, x, y, r):
        """True when the disc (x, y, r) covers only free cells."""
        c0, c1 = int(math.floor((x - r - self.ox) / self.res)), int(math.floor((x + r - self.ox) / self.res))
        r0, r1 = int(math.floor((y - r - self.oy) / self.res)), int(math.floor((y + r - self.oy) / self.res))
        for cy in range(r0, r1 + 1):
            for cx in range(c0, c1 + 1):
                px = min(max(x, self.ox + cx * self.res), self.ox + (cx + 1) * self.res)
                py = min(max(y, self.oy + cy * self.res), self.oy + (cy + 1) * self.res)
                if (px - x) ** 2 + (py - y) ** 2 >= r * r:
                    continue
                if not (0 <= cx < self.w and 0 <= cy < self.h) or not self.free[cy][cx]:
                    return False
        return True


def check_geometry(path, data_dir):
    with open(path, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    meta = doc.pop("scenario")
    here = os.path.dirname(os.path.abspath(path))
    grid = MapGrid(os.path.normpath(os.path.join(here, doc["map"])))
    problems, checked = set(), 0

    def need(what, x, y, r):
        nonlocal checked
        checked += 1
        if not grid.clear(x, y, r):
            problems.add(f"{what} at ({x:.2f}, {y:.2f}) r {r}")
    # Each item over the corners of its own random values.
    for st in corners(doc["start"]):
        need("start", st["x"], st["y"], 0.3)
    for i, goal in enumerate(doc["goals"]):
        for g in corners(goal):
            need(f"goals[{i}]", g["x"], g["y"], 0.3)
    people = doc.get("people") or {}
    for i, walker in enumerate(people.get("walkers") or []):
        for w in corners({k: walker[k] for k in ("waypoints", "offset", "radius", "loop") if k in walker}):
            dx, dy = w.get("offset", [0, 0])
            pts = [(p[0] + dx, p[1] + dy) for p in w["waypoints"]]
            if w.get("loop"):
                pts.append(pts[0])
            r = w.get("radius", 0.25)
            for (ax, ay), (bx, by) in zip(pts, pts[1:] or pts):
                n = max(1, int(math.hypot(bx - ax, by - ay) / 0.05))
                for k in range(n + 1):
                    need(f"walkers[{i}] path", ax + (bx - ax) * k / n, ay + (by - ay) * k / n, r)
    for i, agent in enumerate((people.get("crowd") or {}).get("agents") or []):
        for a in corners({k: agent[k] for k in ("start", "goal", "radius") if k in agent}):
            need(f"crowd.agents[{i}].start", a["start"][0], a["start"][1], a.get("radius", 0.3))
            need(f"crowd.agents[{i}].goal", a["goal"][0], a["goal"][1], a.get("radius", 0.3))
    status = "ok" if not problems else "NOT CLEAR: " + "; ".join(sorted(problems)[:12])
    print(f"{meta['name']:<20} {checked:>7} points checked: {status}")
    return not problems


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("files", nargs="*")
    ap.add_argument("--carenav", default=os.path.join(ROOT, "build", "rt", "carenav"))
    data = next((d for d in (os.path.join(ROOT, "..", "shared", "data"), os.path.join(ROOT, "..", "..", "shared", "data"))
                 if os.path.isdir(d)), os.path.join(ROOT, "..", "shared", "data"))
    ap.add_argument("--data", default=os.path.normpath(data), help="the shared data directory (${data})")
    ap.add_argument("--draws", type=int, default=0, help="random instances per scenario (0: the centre values)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep", help="directory for the merged configurations and summaries")
    ap.add_argument("--geometry", action="store_true", help="check free space only, do not run")
    a = ap.parse_args()
    files = a.files or sorted(os.path.join(ROOT, "config", "scenarios", f)
                              for f in os.listdir(os.path.join(ROOT, "config", "scenarios")) if f.endswith(".yaml"))
    if a.geometry:
        return 0 if all([check_geometry(f, a.data) for f in files]) else 1
    out_dir = a.keep or tempfile.mkdtemp(prefix="check-scenarios-")
    os.makedirs(out_dir, exist_ok=True)
    rng = random.Random(a.seed) if a.draws > 0 else None
    print(f"{'scenario':<20} {'#':>2} {'outcome':<10} {'t_goal':>7} {'min_d':>6} {'coll':>4} {'cpu_s':>6}")
    failures = 0
    for path in files:
        for k in range(max(a.draws, 1)):
            meta, missing, cfg = build(path, rng, a.data)
            name = meta["name"]
            if missing:
                print(f"{name:<20} skipped: missing {', '.join(missing)} in {a.data}")
                break
            cfg_path = os.path.join(out_dir, f"{name}_{k}.yaml")
            sum_path = os.path.join(out_dir, f"{name}_{k}.json")
            with open(cfg_path, "w", encoding="utf-8") as f:
                yaml.safe_dump(cfg, f, sort_keys=False)
            c0 = cpu_children()
            p = subprocess.run([a.carenav, "--config", cfg_path, "--fast", "--quiet", "--summary", sum_path],
                               capture_output=True, text=True)
            cpu = cpu_children() - c0
            if p.returncode == 2 or not os.path.exists(sum_path):
                print(f"{name:<20} {k:>2} ERROR exit {p.returncode}: {p.stderr.strip()[:400]}")
                failures += 1
                continue
            with open(sum_path, encoding="utf-8") as f:
                s = json.load(f)
            tg = s.get("time_to_goal_s")
            md = s.get("min_person_distance_m")
            print(f"{name:<20} {k:>2} {s['outcome']:<10} {tg if tg is None else round(tg, 1)!s:>7} "
                  f"{md if md is None else round(md, 2)!s:>6} {len(s.get('collisions', [])):>4} {cpu:6.2f}")
    print(f"merged configurations and summaries in {out_dir}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
