#!/usr/bin/env python3
"""The spread of a pile ensemble (issue 32): per material, the mean and sample standard deviation
over its piles of theta_S, height, base radius, solid fraction and coordination, read from
sandpile.h5 artifacts (workflows/sandpile-ensemble.yaml).

    sandpile_ensemble.py PILE.h5 ...
Prints one markdown row per pile, then one row per material (mean ± sd, and the number of piles).
A pile written before /summary/solid_fraction existed shows it as "—" and is left out of its mean.
Needs h5py and numpy.
"""
import math
import sys
from collections import defaultdict

import h5py
import numpy as np

from sandpile_table import text

FIGURES = [("slope_angle_deg", "θ_S (°)", 1.0, 2), ("height", "height (cm)", 100.0, 1),
           ("base_radius", "base radius (cm)", 100.0, 1), ("solid_fraction", "solid fraction", 1.0, 3),
           ("coordination_number", "coordination", 1.0, 2)]


def figures(path):
    with h5py.File(path, "r") as f:
        s = f["summary"]
        values = {key: (s[key][()] * scale if key in s else math.nan) for key, _, scale, _ in FIGURES}
        return text(f["material/name"][()]), int(f["radii/seed"][()].ravel()[0]), values


def cell(value, digits):
    return "—" if math.isnan(value) else f"{value:.{digits}f}"


def main(paths):
    header = "| material | seed | " + " | ".join(name for _, name, _, _ in FIGURES) + " |"
    print(header)
    print("|" + "---|" * (len(FIGURES) + 2))
    by_material = defaultdict(list)
    for path in paths:
        material, seed, values = figures(path)
        by_material[material].append(values)
        print(f"| {material} | {seed} | " + " | ".join(cell(values[k], d) for k, _, _, d in FIGURES) + " |")
    print()
    print("| material | piles | " + " | ".join(name for _, name, _, _ in FIGURES) + " |")
    print("|" + "---|" * (len(FIGURES) + 2))
    for material, rows in sorted(by_material.items()):
        cells = []
        for key, _, _, digits in FIGURES:
            v = np.array([r[key] for r in rows if not math.isnan(r[key])])
            sd = f" ± {v.std(ddof=1):.{digits}f}" if v.size > 1 else ""
            cells.append(f"{v.mean():.{digits}f}{sd}" if v.size else "—")
        print(f"| {material} | {len(rows)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
