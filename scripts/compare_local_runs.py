#!/usr/bin/env python3
"""The error of one tidepile-local run against another of the same pile and forcing (issue 31):
the window's kinetic-energy peak and its time, the grains displaced by more than 0.1 radius over
the window (ids and displacements), and the fraction of steps each integrated.

    compare_local_runs.py EXACT.h5 OTHER.h5      one line per measure, EXACT | OTHER
"""
import sys

import h5py
import numpy as np


def window_summary(path):
    with h5py.File(path, "r") as f:
        hold_s = f["window/hold"][()]
        times = f["snapshot_times"][:]
        first = next(k for k in range(len(times)) if times[k, 0] >= hold_s - 1e-6)  # the hold's end
        moved_m = np.linalg.norm(f["final/position"][:] - f[f"snapshots/{first:06d}/position"][:], axis=1)
        over_radius = np.where(f["grains/fixed"][:] == 1, 0.0, moved_m / f["grains/radius"][:])
        kinetic_J = f["series/kinetic_translational"][:] + f["series/kinetic_rotational"][:]
        in_window = f["series/time"][:] >= hold_s
        peak = int(np.argmax(np.where(in_window, kinetic_J, -1.0)))
        return {"over_radius": over_radius, "peak_J": kinetic_J[peak],
                "peak_min": f["series/forcing_time"][peak] / 60.0,
                "fraction": f["summary/integrated_fraction"][()], "naps": f["summary/naps"][()],
                "floor_J": f["summary/hold_max_kinetic_energy"][()]}


def main(exact_path, other_path):
    a, b = window_summary(exact_path), window_summary(other_path)
    da, db = a["over_radius"], b["over_radius"]
    ids_a, ids_b = set(np.flatnonzero(da > 0.1)), set(np.flatnonzero(db > 0.1))
    print(f"peak {a['peak_J']:.3g} J at {a['peak_min']:+.1f} min | {b['peak_J']:.3g} J at {b['peak_min']:+.1f} min")
    print(f"displaced > 0.1 r: {len(ids_a)} | {len(ids_b)}; same ids: {ids_a == ids_b}; "
          f"largest difference of a displacement: {np.max(np.abs(da - db)):.3g} r")
    print(f"largest displacement {da.max():.3f} r | {db.max():.3f} r")
    print(f"steps integrated {a['fraction']:.3f} | {b['fraction']:.3f}; naps {a['naps']:.0f} | {b['naps']:.0f}")
    print(f"largest kinetic energy of the hold {a['floor_J']:.3g} J | {b['floor_J']:.3g} J")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    main(sys.argv[1], sys.argv[2])
