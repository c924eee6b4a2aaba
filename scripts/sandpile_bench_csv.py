#!/usr/bin/env python3
"""A settled sandpile as a bed of tidepile-bench-dem (`--scene open --csv BED.csv`): every grain, free
and floor, in stable-id order, the order the sandpile build's scene holds them in (the free grains by
release, then the floor), so that the bench times the build's memory order (`--order file`) against
the engine's (`--order engine`) on the pile's own contacts.

    sandpile_bench_csv.py SANDPILE.h5 BED.csv

Columns as shared/bench/pile-2000.csv: id, frozen, x, y, z, radius, mass (SI). Needs h5py and numpy.
"""
import sys

import h5py
import numpy as np


def main(pile_path, out_path):
    with h5py.File(pile_path, "r") as f:
        g = f["grains"]
        ids = g["id"][()]
        order = np.argsort(ids, kind="stable")
        x, r, m, fixed = g["position"][()], g["radius"][()], g["mass"][()], g["fixed"][()]
    with open(out_path, "w") as out:
        out.write(f"# {pile_path}: every grain in stable-id order (the build's scene order); SI units\n")
        out.write("# frozen=1: sphere of the rigid floor (never moves); frozen=0: free grain\n")
        out.write("id,frozen,x,y,z,radius,mass\n")
        for i in order:
            out.write(f"{ids[i]},{int(fixed[i])},{x[i, 0]!r},{x[i, 1]!r},{x[i, 2]!r},{r[i]!r},{m[i]!r}\n")
    print(f"{out_path}: {len(order)} grains, {int((fixed == 0).sum())} free")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
