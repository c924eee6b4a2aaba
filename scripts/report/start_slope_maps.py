#!/usr/bin/env python3
"""The start slope theta_0 over the surface for three models of the asteroid's gravity, and how far
each lattice's is from the homogeneous ellipsoid's (issue 28, docs/forcing.md), from the outputs of
workflows/start-slope-maps.yaml:
    /usr/bin/python3 scripts/report/start_slope_maps.py OUTPUTS_DIR OUT_DIR
Writes OUT_DIR/start-slope-maps.png and prints a Markdown table of the differences."""
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DEG = 180.0 / math.pi
MODELS = (("searched_hcp", "sphere sum, hcp lattice, offset searched (old default)", "spheres: hcp, searched (old)"),
          ("symmetric_fcc", "sphere sum, fcc lattice placed symmetrically (default)", "spheres: fcc, symmetric"),
          ("ellipsoid", "homogeneous ellipsoid (exact field)", "homogeneous ellipsoid"))


def read(outputs, key):
    with h5py.File(os.path.join(outputs, f"forcing_{key}", f"forcing_{key}.h5"), "r") as f:
        return (f["map/longitude"][()] * DEG, f["map/latitude"][()] * DEG, f["map/start_slope"][()] * DEG,
                f["start_slope/poles"][()] * DEG)


def main(outputs, out_dir):
    maps = {key: read(outputs, key) for key, _, _ in MODELS}
    lon, lat, reference, _ = maps["ellipsoid"]
    fig, axes = plt.subplots(2, 3, figsize=(14, 6.4), layout="constrained")
    top = max(m[2].max() for m in maps.values())
    for ax, (key, _, short) in zip(axes[0], MODELS):
        mesh = ax.pcolormesh(lon, lat, maps[key][2], shading="nearest", cmap="viridis", vmin=0, vmax=top)
        ax.set(title=short, xlabel="longitude [°]", ylabel="latitude [°]", aspect="equal")
    fig.colorbar(mesh, ax=axes[0].tolist(), label="θ₀ [°]")
    weights = np.cos(np.radians(lat))[:, None] * np.ones_like(reference)
    print("| F_A model | θ₀ at p_x, p_y, p_z (°) | θ₀ − ellipsoid's: area-weighted rms (°) | largest (°) |")
    print("|---|---|---|---|")
    for ax, (key, title, _) in zip(axes[1], MODELS):
        diff = maps[key][2] - reference
        rms = math.sqrt(float((weights * diff ** 2).sum() / weights.sum()))
        poles = ", ".join(f"{v:.3f}" for v in maps[key][3][:3])
        print(f"| {title} | {poles} | {rms:.3f} | {np.abs(diff).max():.3f} |")
        if key == "ellipsoid":
            ax.axis("off")
            ax.text(0.5, 0.5, "θ₀ − θ₀(ellipsoid):\nlattice noise in the slope", ha="center", va="center",
                    transform=ax.transAxes)
            continue
        mesh2 = ax.pcolormesh(lon, lat, diff, shading="nearest", cmap="RdBu_r", vmin=-5, vmax=5)
        ax.set(title=f"minus the ellipsoid's (rms {rms:.2f}°)", xlabel="longitude [°]", ylabel="latitude [°]",
               aspect="equal")
    fig.colorbar(mesh2, ax=axes[1].tolist(), label="θ₀ − θ₀(ellipsoid) [°]")
    fig.suptitle("Slope at the start of the record (18 R_E, trajectory 6) for three models of F_A")
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "start-slope-maps.png")
    fig.savefig(path, dpi=80, metadata={"Software": None})
    print(path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
