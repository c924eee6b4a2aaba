#!/usr/bin/env python3
"""Compares two tidepile-local flyby runs of the same pile and site over different windows (e.g. the
full 18 R_E window against the ±6 R_E one; not reference runs, whose forcing time stands still): kinetic energy and grain displacements over the window the
shorter run covers, and how far apart the two piles are there.

    /usr/bin/python3 scripts/window_comparison.py LONG.h5 SHORT.h5 [--png FIGURE.png] [--labels A B]

Displacements are taken between the snapshots of each run nearest to the short run's window start
(after its hold) and end; the table says which forcing times those are.
"""
import argparse

import h5py
import numpy as np

TENTH_RADIUS = 0.1  # the avalanche stage's default displacement threshold [radii]


def load(path):
    with h5py.File(path, "r") as f:
        times = f["/snapshot_times"][()]
        return {
            "forcing_time": f["/series/forcing_time"][()],
            "time": f["/series/time"][()],
            "ke_trans": f["/series/kinetic_translational"][()],
            "ke_rot": f["/series/kinetic_rotational"][()],
            "snapshot_forcing_time": times[:, 1],
            "snapshot_time": times[:, 0],
            "positions": [f[f"/snapshots/{k:06d}/position"][()] for k in range(len(times))],
            "radius": f["/grains/radius"][()],
            "free": f["/grains/fixed"][()] == 0,
            "window": (f["/window/start_time"][()], f["/window/end_time"][()]),
            "hold": f["/window/hold"][()],
        }


def snapshot_near(run, forcing_time, after_hold=True):
    """Index of the snapshot nearest `forcing_time`, among those after the hold."""
    eligible = run["snapshot_time"] >= (run["hold"] if after_hold else 0.0)
    candidates = np.flatnonzero(eligible)
    return candidates[np.argmin(np.abs(run["snapshot_forcing_time"][candidates] - forcing_time))]


def displaced(run, start, end):
    moved = np.linalg.norm(run["positions"][end] - run["positions"][start], axis=1) / run["radius"]
    moved[~run["free"]] = 0.0
    return moved


def in_window(run, window):
    mask = (run["forcing_time"] >= window[0]) & (run["forcing_time"] <= window[1]) & (run["time"] >= run["hold"])
    return mask


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("long")
    parser.add_argument("short")
    parser.add_argument("--png")
    parser.add_argument("--labels", nargs=2, default=["long window", "short window"])
    args = parser.parse_args()
    runs = [load(args.long), load(args.short)]
    window = runs[1]["window"]
    print(f"common window: forcing time {window[0]:.1f} s to {window[1]:.1f} s from perigee")
    print()
    print("| run | snapshots used (min from perigee) | peak KE in window [J] (min) | translational KE: median in window [J]"
          " | grains displaced > 0.1 r | largest displacement [r] |")
    print("|---|---|---|---|---|---|")
    moved = []
    ends = []
    for label, run in zip(args.labels, runs):
        start, end = snapshot_near(run, window[0]), snapshot_near(run, window[1])
        ends.append((start, end))
        m = displaced(run, start, end)
        moved.append(m)
        mask = in_window(run, window)
        total = run["ke_trans"][mask] + run["ke_rot"][mask]
        peak = np.argmax(total)
        t_start, t_end = run["snapshot_forcing_time"][start] / 60, run["snapshot_forcing_time"][end] / 60
        print(f"| {label} | {t_start:+.1f} to {t_end:+.1f} | {total[peak]:.3g} ({run['forcing_time'][mask][peak] / 60:+.1f})"
              f" | {np.median(run['ke_trans'][mask]):.3g} | {int(np.sum(m > TENTH_RADIUS))} | {m.max():.3g} |")
    print()
    for which, name in ((0, "start"), (1, "end")):
        a = runs[0]["positions"][ends[0][which]]
        b = runs[1]["positions"][ends[1][which]]
        free = runs[0]["free"]
        apart = np.linalg.norm(a - b, axis=1)[free] / runs[0]["radius"][free]
        print(f"the two piles at the window's {name}: RMS {np.sqrt(np.mean(apart**2)):.3g} r, largest {apart.max():.3g} r"
              f" apart; grains beyond 0.1 r apart: {int(np.sum(apart > TENTH_RADIUS))}")
    both = np.sum((moved[0] > TENTH_RADIUS) & (moved[1] > TENTH_RADIUS))
    print(f"grains displaced > 0.1 r in both runs: {int(both)}")
    if args.png:
        plot(runs, args.labels, window, args.png)


def plot(runs, labels, window, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.2))
    for run, label, style in zip(runs, labels, ("-", "--")):
        after = run["time"] >= run["hold"]
        minutes = run["forcing_time"][after] / 60
        ax.semilogy(minutes, run["ke_trans"][after], style, lw=1, label=f"{label}: translational")
        ax.semilogy(minutes, run["ke_trans"][after] + run["ke_rot"][after], style, lw=1, alpha=0.5,
                    label=f"{label}: total")
    ax.axvspan(window[0] / 60, window[1] / 60, color="0.9", zorder=0)
    ax.set_xlabel("time from perigee [min]")
    ax.set_ylabel("kinetic energy [J]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main()
