#!/usr/bin/env python3
"""The error table of the quiescence study (workflows/study-quiescence.yaml, issue 31).

For every pile (material x seed): the exact run and the grain-quiescent run of the same quiet start,
their whole-stage wall times (the artifacts' own, with the threads they ran on), the fractions of
steps and of grain-steps the quiescent run integrated, and its error against the exact run: each
exact event beside the nearest quiescent one (time difference, peak ratio), the grains displaced by
more than 0.1 radius (the same ids?, the largest difference of a displacement) and the
classification. Then per material the spread between its piles' exact runs, which an error must
stay within, and, where the study's no-flyby reference ran, the exact run's classification against
it (what the planet did, not the pile on its own).

    study_quiescence.py OUTPUTS_DIR [STAGE]

OUTPUTS_DIR = .../runs/study-quiescence/outputs; STAGE: the stage measured against `exact`
(`quiescent` unless named; `fast` in workflows/study-quiescence-window.yaml), its events in
`events_<STAGE>`.

Prints markdown; needs h5py and numpy.
"""
import glob
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_local_runs import events, window_summary  # noqa: E402


def matrix_point(path):
    """{'material': ..., 'seed': ...} from an output's name, e.g. material=gravel,seed=2.h5."""
    return dict(part.split("=", 1) for part in os.path.basename(path)[:-3].split(","))


def run_facts(outputs, stage, events_stage, point_name):
    local = os.path.join(outputs, stage, point_name)
    with h5py.File(local, "r") as f:
        wall_s, threads = f.attrs["wall_time_s"], f.attrs["threads"]
    with h5py.File(os.path.join(outputs, events_stage, point_name), "r") as f:
        classification = f["classification"][()].decode()
    return {"summary": window_summary(local), "wall_s": wall_s, "threads": threads,
            "events": events(os.path.join(outputs, events_stage, point_name)), "class": classification}


def event_errors(exact, other):
    """Largest |time difference| (min) and the range of peak ratios over the exact run's events."""
    if not exact or not other:
        return None
    pairs = [min(other, key=lambda e: abs(e[0] - t)) for t, _ in exact]
    dt = max(abs(u - t) for (t, _), (u, _) in zip(exact, pairs))
    ratios = [q / p for (_, p), (_, q) in zip(exact, pairs)]
    return dt, min(ratios), max(ratios)


def main(outputs, stage="quiescent"):
    rows, by_material = [], {}
    for path in sorted(glob.glob(os.path.join(outputs, "exact", "*.h5"))):
        name = os.path.basename(path)
        point = matrix_point(path)
        a = run_facts(outputs, "exact", "events_exact", name)
        b = run_facts(outputs, stage, f"events_{stage}", name)
        da, db = a["summary"]["over_radius"], b["summary"]["over_radius"]
        ids_a, ids_b = set(np.flatnonzero(da > 0.1)), set(np.flatnonzero(db > 0.1))
        errors = event_errors(a["events"], b["events"])
        rows.append((point, a, b, ids_a == ids_b, len(ids_a), len(ids_b), float(np.max(np.abs(da - db))), errors))
        against = os.path.join(outputs, "events_against_reference", name)
        if os.path.exists(against):
            with h5py.File(against, "r") as f:
                a["against_reference"] = (f["classification"][()].decode(),
                                          int(f["summary/displaced_grains_against_reference"][()]))
        by_material.setdefault(point["material"], []).append(a)
    print(f"| material | seed | exact: wall (threads) | {stage}: wall | steps / grain-steps integrated | "
          f"events exact / {stage} | largest event time error | peak ratio | grains > 0.1 r (same ids) | "
          f"largest displacement difference | classification exact / {stage} |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for point, a, b, same, na, nb, worst, errors in rows:
        dt = f"{errors[0]:.1f} min" if errors else "—"
        ratio = f"{errors[1]:.2f}–{errors[2]:.2f}" if errors else "—"
        print(f"| {point['material']} | {point['seed']} | {a['wall_s']:.0f} s ({a['threads']}) | "
              f"{b['wall_s']:.0f} s | {b['summary']['fraction']:.3f} / {b['summary']['grain_fraction']:.3f} | "
              f"{len(a['events'])} / {len(b['events'])} | {dt} | {ratio} | {na} / {nb} ({'yes' if same else 'no'}) | "
              f"{worst:.3f} r | {a['class']} / {b['class']} |")
    print()
    print("| material | exact runs over its piles: events | largest event peak | grains > 0.1 r | largest displacement | "
          "classifications | against the no-flyby reference: classification (grains the planet displaced) |")
    print("|---|---|---|---|---|---|---|")
    for material, runs in by_material.items():
        counts = [len(r["events"]) for r in runs]
        peaks = [max((p for _, p in r["events"]), default=0.0) for r in runs]
        moved = [int(np.sum(r["summary"]["over_radius"] > 0.1)) for r in runs]
        largest = [float(np.max(r["summary"]["over_radius"])) for r in runs]
        print(f"| {material} | {min(counts)}–{max(counts)} | {min(peaks):.2g}–{max(peaks):.2g} J | "
              f"{min(moved)}–{max(moved)} | {min(largest):.3f}–{max(largest):.3f} r | "
              f"{', '.join(sorted(set(r['class'] for r in runs)))} | "
              f"{'; '.join(f'{c} ({g})' for c, g in (r['against_reference'] for r in runs if 'against_reference' in r)) or '—'} |")


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
