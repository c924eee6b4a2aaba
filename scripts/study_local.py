#!/usr/bin/env python3
"""Work-precision table and figure of the local-simulation study (workflows/study-local.yaml).

For each axis (start distance, steps per contact, critical speed) every run is compared with the
finest run of that axis over the window all of them cover:
  - KE error: the largest |E_k(t) - E_k,ref(t)| over that window, relative to the reference's
    largest E_k there (E_k interpolated linearly onto the reference's samples, in forcing time);
  - position error: the RMS over free grains of |x - x_ref| / r at the reference's snapshot
    nearest to the common window's end and the run's snapshot nearest to that time;
  - events and displaced grains as the avalanche stage finds them (whole window of each run).

Usage: study_local.py OUTPUTS_DIR [FIGURE.png]   (OUTPUTS_DIR = .../runs/study-local/outputs)
Prints a markdown table; needs h5py and numpy (matplotlib for the figure).
"""
import os
import sys

import h5py
import numpy as np

AXES = [  # (local stage, avalanche stage, axis name, label, unit, finest value)
    ("by_start", "avalanche_by_start", "start_distance", "start distance", "R_E", "18"),
    ("by_step", "avalanche_by_step", "samples", "steps per contact", "", "60"),
    ("by_critical_speed", "avalanche_by_critical_speed", "critical_speed", "critical speed", "m/s", "0"),
    ("by_step_held", "avalanche_by_step_held", "samples", "steps per contact, ±6 R_E, hold 800 s", "", "60"),
    ("by_critical_speed_held", "avalanche_by_critical_speed_held", "critical_speed",
     "critical speed, ±6 R_E, hold 800 s", "m/s", "0"),
]


def runs_of(outputs, stage, axis):
    """{axis value (string): path} of a stage's outputs."""
    folder = os.path.join(outputs, stage)
    runs = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith(".h5") and name.startswith(axis + "="):
            runs[name[len(axis) + 1:-3]] = os.path.join(folder, name)
    return runs


def kinetic_energy(f):
    t = f["series/forcing_time"][()]
    return t, f["series/kinetic_translational"][()] + f["series/kinetic_rotational"][()]


def snapshot_near(f, forcing_time):
    """(free-grain ids, positions) at the snapshot nearest forcing_time, and that snapshot's time."""
    times = f["snapshot_times"][()][:, 1]
    i = int(np.argmin(np.abs(times - forcing_time)))
    free = f["grains/fixed"][()] == 0
    position = f["snapshots/%06d/position" % i][()][free]
    return f["grains/id"][()][free], position, times[i]


def compare(run, ref, window):
    t_ref, e_ref = kinetic_energy(ref)
    t, e = kinetic_energy(run)
    inside = (t_ref >= window[0]) & (t_ref <= window[1])
    e_on_ref = np.interp(t_ref[inside], t, e)
    ke_error = np.max(np.abs(e_on_ref - e_ref[inside])) / np.max(e_ref[inside])
    ids_ref, x_ref, t_snap = snapshot_near(ref, window[1])
    ids, x, t_run = snapshot_near(run, t_snap)
    order = {i: k for k, i in enumerate(ids)}
    matched = np.array([order[i] for i in ids_ref])
    radius = run["grains/radius"][()][run["grains/fixed"][()] == 0][matched]
    position_error = np.sqrt(np.mean(np.sum((x[matched] - x_ref) ** 2, axis=1) / radius**2))
    return ke_error, position_error, abs(t_run - t_snap)


def main():
    outputs = sys.argv[1]
    figure = sys.argv[2] if len(sys.argv) > 2 else None
    print("| axis | value | dt (s) | window (min) | wall (s) | KE error | position error (r) "
          "| snapshot offset (s) | events | displaced grains | max displacement (r) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    curves = []
    for stage, avalanche_stage, axis, label, unit, finest in AXES:
        if not os.path.isdir(os.path.join(outputs, stage)):
            continue  # a stage the campaign has not run
        runs = runs_of(outputs, stage, axis)
        avalanches = runs_of(outputs, avalanche_stage, axis)
        files = {v: h5py.File(p, "r") for v, p in runs.items()}
        window = (max(f["window/start_time"][()] for f in files.values()),
                  min(f["window/end_time"][()] for f in files.values()))
        ref = files[finest]
        for value in sorted(files, key=float, reverse=(axis != "samples" and axis != "critical_speed")):
            f = files[value]
            ke_error, position_error, offset = compare(f, ref, window) if value != finest else (0, 0, 0)
            with h5py.File(avalanches[value], "r") as a:
                events = int(a["summary/event_count"][()])
                displaced = int(a["summary/displaced_grains"][()])
                max_disp = float(a["summary/max_displacement_over_radius"][()])
            minutes = (f["window/end_time"][()] - f["window/start_time"][()]) / 60
            mark = " (reference)" if value == finest else ""
            print(f"| {label} | {value} {unit}{mark} | {f['window/dt'][()]:.3g} | {minutes:.0f} "
                  f"| {f.attrs['wall_time_s']:.0f} | {ke_error:.2e} | {position_error:.2e} | {offset:.0f} "
                  f"| {events} | {displaced} | {max_disp:.3f} |")
            t, e = kinetic_energy(f)
            curves.append((label, f"{value} {unit}", t, e, window))
    if figure:
        draw(curves, figure)


def draw(curves, figure):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(dict.fromkeys(c[0] for c in curves))
    fig, axes = plt.subplots(len(labels), 1, figsize=(8, 3 * len(labels)), sharex=True)
    for ax, label in zip(axes, labels):
        for _, value, t, e, window in (c for c in curves if c[0] == label):
            inside = (t >= window[0]) & (t <= window[1])
            ax.semilogy(t[inside] / 60, e[inside], label=value, lw=1)
        ax.set_title(label)
        ax.set_ylabel("kinetic energy (J)")
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time from perigee (min)")
    fig.tight_layout()
    fig.savefig(figure, dpi=110)


if __name__ == "__main__":
    main()
