#!/usr/bin/env python3
"""The error of one tidepile-local run against another of the same pile and forcing (issue 31):
the window's kinetic-energy peak and its time, the grains displaced by more than 0.1 radius over
the window (ids and displacements), the fraction of steps and of grain-steps each integrated, and
with their tidepile-avalanche artifacts, each event of EXACT beside the nearest of OTHER.

    compare_local_runs.py EXACT.h5 OTHER.h5 [EXACT_AVALANCHE.h5 OTHER_AVALANCHE.h5]
                                                 one line per measure, EXACT | OTHER
    compare_local_runs.py --keep EXACT.h5 EXACT_AVALANCHE.h5 KEPT.json
                                                 keeps what the comparison reads of a run (a few
                                                 tens of kB, for docs/results/exact/), so that a
                                                 later session compares against it without its
                                                 artifacts (hours of exact run): KEPT.json then
                                                 stands for EXACT.h5, and for EXACT_AVALANCHE.h5
                                                 when that is given as "-"
"""
import json
import os
import sys

import h5py
import numpy as np


def window_summary(path):
    if path.endswith(".json"):
        with open(path) as f:
            kept = json.load(f)
        return dict(kept["summary"], over_radius=np.array(kept["summary"]["over_radius"]))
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
                # an exact run before 2026-12-24 (seventh session) wrote 0 grain-steps: it integrated all
                "grain_fraction": f["summary/integrated_grain_fraction"][()]
                if f["summary/integrated_grain_fraction"][()] > 0 else f["summary/integrated_fraction"][()],
                "floor_J": f["summary/hold_max_kinetic_energy"][()]}


def events(path):
    """(peak forcing time in min, peak kinetic energy in J) of each event of an avalanche artifact."""
    if path.endswith(".json"):
        with open(path) as f:
            return [tuple(e) for e in json.load(f)["events"]]
    with h5py.File(path, "r") as f:
        return list(zip(f["events/peak_forcing_time"][:] / 60.0, f["events/peak_kinetic_energy"][:]))


def compare_events(exact_path, other_path):
    a, b = events(exact_path), events(other_path)
    print(f"events {len(a)} | {len(b)}")
    for t, peak in a:
        if not b:
            print(f"  {t:+.1f} min {peak:.2g} J | none")
            continue
        u, other_peak = min(b, key=lambda e: abs(e[0] - t))
        print(f"  {t:+.1f} min {peak:.2g} J | {u:+.1f} min {other_peak:.2g} J "
              f"({u - t:+.1f} min, peak x{other_peak / peak:.2f})")


def main(exact_path, other_path, avalanche_paths=()):
    a, b = window_summary(exact_path), window_summary(other_path)
    da, db = a["over_radius"], b["over_radius"]
    ids_a, ids_b = set(np.flatnonzero(da > 0.1)), set(np.flatnonzero(db > 0.1))
    print(f"peak {a['peak_J']:.3g} J at {a['peak_min']:+.1f} min | {b['peak_J']:.3g} J at {b['peak_min']:+.1f} min")
    print(f"displaced > 0.1 r: {len(ids_a)} | {len(ids_b)}; same ids: {ids_a == ids_b}; "
          f"largest difference of a displacement: {np.max(np.abs(da - db)):.3g} r")
    print(f"largest displacement {da.max():.3f} r | {db.max():.3f} r")
    print(f"steps integrated {a['fraction']:.3f} | {b['fraction']:.3f}; grain-steps {a['grain_fraction']:.3f} | "
          f"{b['grain_fraction']:.3f}; naps {a['naps']:.0f} | {b['naps']:.0f}")
    print(f"largest kinetic energy of the hold {a['floor_J']:.3g} J | {b['floor_J']:.3g} J")
    if avalanche_paths:
        compare_events(*avalanche_paths)


def keep(run_path, avalanche_path, out_path):
    summary = window_summary(run_path)
    with h5py.File(avalanche_path, "r") as f:
        classification = f["classification"][()].decode()
    with h5py.File(run_path, "r") as f:
        provenance = {k: (f.attrs[k].item() if hasattr(f.attrs[k], "item") else f.attrs[k])
                      for k in ("producer_version", "input_hashes_yaml", "threads", "wall_time_s")}
    kept = {"provenance": provenance, "classification": classification, "events": [list(map(float, e)) for e in events(avalanche_path)],
            "summary": {k: (np.round(v, 6).tolist() if k == "over_radius" else float(v)) for k, v in summary.items()}}
    with open(out_path + ".tmp", "w") as f:
        json.dump(kept, f, indent=0)
    os.replace(out_path + ".tmp", out_path)


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--keep":
        keep(*sys.argv[2:])
    elif len(sys.argv) in (3, 5):
        avalanche = tuple(sys.argv[1] if a == "-" else a for a in sys.argv[3:])
        main(sys.argv[1], sys.argv[2], avalanche)
    else:
        raise SystemExit(__doc__)
