#!/usr/bin/env python3
"""Rows of docs/sandpile.md's table of the default piles, read from sandpile.h5 artifacts.

    python3 scripts/sandpile_table.py .tidepile/runs/sandpiles/outputs/pile/*.h5
Needs h5py. One markdown row per artifact; the wall time is the artifact's own (wall_time_s, with
the thread count it was built with).
"""
import sys

import h5py


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def row(path):
    with h5py.File(path, "r") as f:
        s = {k: f["summary"][k][()] for k in f["summary"]}
        b = f["build"]
        material = text(f["material/name"][()])
        lifts = int(b["funnel_lifts"][()]) if "funnel_lifts" in b else 0
        outlet = b["funnel/outlet_height"][()]
        start = b["funnel/initial_outlet_height"][()] if "funnel/initial_outlet_height" in b else outlet
        top = s["height"] + f["floor/mean_top"][()]
        pour = (f"all released by {b['last_release_time'][()]:.0f} s; {lifts} lifts, outlet {100 * start:.0f} → "
                f"{100 * outlet:.0f} cm ({100 * (outlet - top):.1f} cm above the pile top); funnel removed at "
                f"{b['pour_end_time'][()]:.0f} s")
        ledger = f["error_estimates/energy_balance_relative"][()]
        steps = f"{int(b['steps'][()]):,}".replace(",", " ")
        return (f"| {material} | {100 * s['height']:.1f} cm | {s['slope_angle_deg']:.1f}° ± {s['slope_angle_stderr_deg']:.1f}° "
                f"| {100 * s['base_radius']:.1f} cm | {int(s['free_grains'])} / {int(s['floor_grains'])} "
                f"| {s['coordination_number']:.2f} | {100 * s['max_overlap_fraction']:.3f} % | {100 * ledger:.2f} % "
                f"| {pour} | {s['settled_time']:.0f} s | {steps} | {f.attrs['wall_time_s']:.0f} s "
                f"({int(f.attrs['threads'])} thread{'s' if int(f.attrs['threads']) > 1 else ''}) |")


if __name__ == "__main__":
    for p in sys.argv[1:]:
        print(row(p))
