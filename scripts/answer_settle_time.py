#!/usr/bin/env python3
"""When a local run's answer is settled (issue 31, lever 3 on the outgoing leg): for each run, the
earliest snapshot from which on every grain stays within TOL radii of its displacement at the
window's end and the set of grains displaced beyond 0.1 r is the end's set; then, for each
snapshot time after perigee, how many runs an end there would have answered otherwise, and the
planet distance there.

    answer_settle_time.py [--tol 0.05] LOCAL.h5 ...
"""
import argparse

import h5py
import numpy as np

DISPLACED_OVER_RADIUS = 0.1  # paper Fig. 12: a grain displaced beyond a tenth of its radius
EARTH_RADIUS_M = 6.371e6


def displacements_over_radius(f):
    """(snapshot forcing times in min, displacement / r of each free grain at each snapshot, at the end)."""
    hold_s = f["window/hold"][()]
    times = f["snapshot_times"][:]
    first = next(k for k in range(len(times)) if times[k, 0] >= hold_s - 1e-6)  # the hold's end
    free = f["grains/fixed"][:] == 0
    radius = f["grains/radius"][:][free]
    start = f[f"snapshots/{first:06d}/position"][:][free]
    at = [np.linalg.norm(f[f"snapshots/{k:06d}/position"][:][free] - start, axis=1) / radius
          for k in range(first, len(times))]
    end = np.linalg.norm(f["final/position"][:][free] - start, axis=1) / radius
    return times[first:, 1] / 60.0, np.array(at), end


def settled_from(times_min, at, end, tol):
    """The earliest snapshot time from which on the answer is the end's."""
    settled = times_min[-1]
    for k in range(len(times_min) - 1, -1, -1):
        same_set = np.array_equal(at[k] > DISPLACED_OVER_RADIUS, end > DISPLACED_OVER_RADIUS)
        if not (same_set and np.abs(at[k] - end).max() < tol):
            break
        settled = times_min[k]
    return settled


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tol", type=float, default=0.05, help="radii (the issue's 0.05 r)")
    parser.add_argument("runs", nargs="+")
    args = parser.parse_args()
    settled, ends = [], None
    for path in args.runs:
        with h5py.File(path, "r") as f:
            times_min, at, end = displacements_over_radius(f)
            if ends is None:
                t, d = f["series/forcing_time"][:] / 60.0, f["series/planet_distance"][:] / EARTH_RADIUS_M
                ends = [(u, float(np.interp(u, t, d))) for u in times_min if u > 0]
        settled.append(settled_from(times_min, at, end, args.tol))
        print(f"{settled[-1]:+8.1f} min  {int((end > DISPLACED_OVER_RADIUS).sum()):4d} displaced, "
              f"largest {end.max():.3f} r  {path}")
    print(f"\nan end at | planet distance | runs it would answer otherwise (of {len(settled)})")
    for u, distance in ends:
        print(f"{u:+8.1f} min | {distance:5.2f} R_E | {sum(s > u + 1e-9 for s in settled)}")


if __name__ == "__main__":
    main()
