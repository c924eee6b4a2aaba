#!/usr/bin/env python3
"""The local runs' tables of docs/local.md: one row per material (flyby and reference run side by
side), then each run's events, from a workflow's outputs directory (apophis-2029*.yaml).

    python3 scripts/local_events_table.py .tidepile/runs/apophis-2029-perigee/outputs [--events N]
Reads outputs/{local,reference,avalanche}/material=M.h5; prints Markdown. Needs h5py and numpy.
"""
import os
import sys

import h5py
import numpy as np

MATERIALS = ["gravel", "glass_beads", "smooth"]
EARTH_RADIUS_M = 6371e3  # the planet_radius default of the flyby stage


def summary(path):
    with h5py.File(path, "r") as f:
        s = {k: f["summary"][k][()] for k in f["summary"]}
        s["classification"] = f["classification"][()].decode() if "classification" in f else None
        s["baseline_source"] = f["detection/baseline_source"][()].decode() if "detection" in f else None
        s["events"] = {k: f["events"][k][()] for k in f["events"]} if "events" in f else {}
    return s


def runs(outputs):
    for material in MATERIALS:
        paths = {stage: os.path.join(outputs, stage, f"material={material}.h5")
                 for stage in ("local", "reference", "avalanche")}
        if all(os.path.exists(p) for p in paths.values()):
            yield material, {stage: summary(p) for stage, p in paths.items()}


def overview(outputs):
    print("| material | peak kinetic energy [J] (time from perigee) | reference: peak [J] | events | displaced > 0.1 r "
          "(surface / interior) | largest displacement [r] | reference: largest displacement [r] | "
          "slope θ_S before → after | against the reference's end: grains > 0.1 r, largest [r], Δθ_S | "
          "classification |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for material, r in runs(outputs):
        a, local, ref = r["avalanche"], r["local"], r["reference"]
        print(f"| {material} | {a['peak_kinetic_energy']:.2e} ({a['forcing_time_of_peak_kinetic_energy'] / 60:+.1f} min) | "
              f"{ref['max_kinetic_energy']:.2e} | {int(a['event_count'])} | {int(a['displaced_grains'])} "
              f"({int(a['displaced_surface_grains'])} / {int(a['displaced_interior_grains'])}) | "
              f"{a['max_displacement_over_radius']:.3g} | {ref['max_displacement_over_radius']:.2g} | "
              f"{a['slope_angle_before_deg']:.2f}° → {a['slope_angle_after_deg']:.2f}° | "
              f"{against_reference(a)} | {a['classification']} |")


def against_reference(a):
    """The end state against the reference run's end (NaN fields: an analysis without a reference)."""
    count = a.get("displaced_grains_against_reference", float("nan"))
    if not np.isfinite(count):
        return "—"
    return (f"{int(count)}, {a['max_displacement_against_reference_over_radius']:.3g}, "
            f"{a['slope_angle_change_against_reference_deg']:+.3g}°")


def events(outputs, most):
    for material, r in runs(outputs):
        e = r["avalanche"]["events"]
        n = len(e.get("peak_kinetic_energy", []))
        print(f"\n**{material}**: {n} events against the {r['avalanche']['baseline_source']} baseline "
              f"{r['avalanche']['baseline_kinetic_energy']:.1e} J" + (f"; the {most} largest:" if n > most else ":"))
        if n == 0:
            continue
        print("\n| time from perigee [min] | planet distance [R_E] | peak kinetic energy [J] | grains displaced > 0.1 r "
              "(at the surface) | largest displacement [r] |")
        print("|---|---|---|---|---|")
        order = sorted(np.argsort(e["peak_kinetic_energy"])[::-1][:most])
        for i in order:
            print(f"| {e['peak_forcing_time'][i] / 60:+.1f} | {e['planet_distance'][i] / EARTH_RADIUS_M:.2f} | "
                  f"{e['peak_kinetic_energy'][i]:.2e} | {int(e['displaced_grains'][i])} ({int(e['surface_grains'][i])}) | "
                  f"{e['max_displacement_over_radius'][i]:.3g} |")


if __name__ == "__main__":
    outputs = sys.argv[1]
    most = int(sys.argv[sys.argv.index("--events") + 1]) if "--events" in sys.argv else 10
    overview(outputs)
    events(outputs, most)
