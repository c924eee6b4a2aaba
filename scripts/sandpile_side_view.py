#!/usr/bin/python3
"""Side view of a sandpile.h5 (tidepile-sandpile): grains as circles in the x-z plane, free grains
green and floor spheres white as in the paper's Fig. 1, with the fitted height and slope in the title.

    python3 scripts/sandpile_side_view.py sandpile.h5 docs/img/sandpile-gravel.png [--title TEXT]
"""
import argparse

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def draw_side_view(sandpile, title=None):
    """The side view of one sandpile.h5 as a matplotlib figure (also drawn by the report)."""
    with h5py.File(sandpile, "r") as f:
        pos = f["/grains/position"][...]
        radius = f["/grains/radius"][...]
        fixed = f["/grains/fixed"][...].astype(bool)
        material = f["/material/name"][()]
        material = material.decode() if isinstance(material, bytes) else str(material)
        summary = {k: float(f["/summary"][k][()]) for k in f["/summary"]}
    # Back to front (far y first) so nearer grains are drawn over farther ones.
    order = pos[:, 1].argsort()[::-1]
    fig, ax = plt.subplots(figsize=(7.0, 2.6), dpi=110)
    patches, colours = [], []
    for i in order:
        patches.append(Circle((pos[i, 0], pos[i, 2]), radius[i]))
        colours.append("#f2f2f2" if fixed[i] else "#3a9a3a")
    ax.add_collection(PatchCollection(patches, facecolor=colours, edgecolor="#202020", linewidth=0.2))
    ax.set_aspect("equal")
    reach = max(abs(pos[:, 0]).max() + radius.max(), 0.1)
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-0.01, max(pos[~fixed, 2].max() + 2 * radius.max(), 0.1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    title = title or (
        f"{material}: N = {int(summary['free_grains'])}, height {summary['height'] * 100:.1f} cm, "
        f"θ_S = {summary['slope_angle_deg']:.1f}° ± {summary['slope_angle_stderr_deg']:.1f}°")
    ax.set_title(title, fontsize=9)
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    return fig


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sandpile")
    parser.add_argument("png")
    parser.add_argument("--title", default=None)
    args = parser.parse_args()
    draw_side_view(args.sandpile, args.title).savefig(args.png)


if __name__ == "__main__":
    main()
