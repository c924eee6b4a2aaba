#!/usr/bin/env python3
"""How close a local run's quiet start holds each grain to sliding or rolling (issue 31, the margin
lever), and where the grains the run displaced rank among them.

    contact_margins.py SANDPILE.h5 LOCAL.h5

A grain's utilisation is the largest over its pair contacts at the quiet start's state
(/quiet_start/state) of |F_T| / (mu_s |F_N|) (the tangential spring, SRM12 eq. 17-19) and of
|M_r| / (mu_r R* |F_N|) (the held rolling spring, beta = 0.5, beta_lim = 1: contact_model.hpp),
at rest (the dashpots carry nothing): 1 is the Coulomb limit. Prints how many free grains are
within 5 %, 1 % and 0.1 % of it, by part, and the rank of the grains displaced most over the window.
Needs h5py and numpy.
"""
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_local_runs import window_summary  # noqa: E402


def utilisation(pile_path, run_path):
    with h5py.File(pile_path, "r") as f:
        k_n, k_t, mu_s, mu_r = (f["material/" + k][()] for k in ("k_n", "k_t", "mu_s", "mu_r"))
    with h5py.File(run_path, "r") as f:
        state = f["quiet_start/state"]
        index = {int(i): k for k, i in enumerate(state["id"][:])}
        p = np.array([index[int(i)] for i in state["pair_id_p"][:]])
        q = np.array([index[int(i)] for i in state["pair_id_q"][:]])
        x, radius = state["position"][:], f["grains/radius"][:]
        spring, rolling = state["pair_tangential_spring"][:], state["pair_rolling_spring"][:]
        free = f["grains/fixed"][:] == 0
    overlap = radius[p] + radius[q] - np.linalg.norm(x[p] - x[q], axis=1)
    normal_N = k_n * np.maximum(overlap, 0)  # SRM12 eq. 16 at rest
    reduced = radius[p] * radius[q] / (radius[p] + radius[q])
    with np.errstate(divide="ignore", invalid="ignore"):
        sliding = np.where(overlap > 0, k_t * np.linalg.norm(spring, axis=1) / (mu_s * normal_N), 0)
        # k_r |theta| / (mu_r R* F_N) with k_r = k_n (0.5 R*)^2
        rolling_u = np.where(overlap > 0, k_n * 0.25 * reduced**2 * np.linalg.norm(rolling, axis=1)
                             / (mu_r * reduced * normal_N), 0)
    per_grain = {}
    for name, u in (("sliding", sliding), ("rolling", rolling_u)):
        g = np.zeros(len(radius))
        np.maximum.at(g, p, u)
        np.maximum.at(g, q, u)
        per_grain[name] = g
    per_grain["either"] = np.maximum(per_grain["sliding"], per_grain["rolling"])
    return per_grain, free


def main(pile_path, run_path):
    per_grain, free = utilisation(pile_path, run_path)
    for name, g in per_grain.items():
        counts = ", ".join(f"{(g[free] >= 1 - d).sum()} within {d:g}" for d in (0.05, 0.01, 0.001))
        print(f"{name}: {counts} of {free.sum()} free grains")
    moved = window_summary(run_path)["over_radius"]  # fixed grains 0
    either = per_grain["either"]
    for i in np.argsort(-np.where(free, moved, -1))[:5]:
        print(f"grain {i}: displaced {moved[i]:.3f} r, utilisation {either[i]:.4f} (sliding "
              f"{per_grain['sliding'][i]:.4f}), rank {(either[free] > either[i]).sum()}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
