#!/usr/bin/env python3
"""Figures of a tidepile run (paper Figs. 1, 4-5, 7, 10-14), drawn with matplotlib from the artifacts.

Called by tidepile-report (which checks the artifacts' layouts first); usable by hand:
    python3 tidepile_report.py --out-dir DIR [--body body.h5] [--forcing forcing.h5]
        [--sandpile TAG sandpile.h5 ...] [--local TAG local.h5 ...] [--reference TAG local.h5 ...] [--avalanche TAG avalanche.h5 ...]
Writes DIR/<figure>.png (and .svg with --svg) and DIR/index.html; prints one line per figure:
"<file>\t<caption>". A missing dataset is an error naming the file and the dataset (exit 2).
"""
import argparse
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Ellipse  # noqa: E402
import numpy as np  # noqa: E402

from report_index import EARTH_RADIUS_M, flyby_scene, informative, run_label, text, write_index  # noqa: E402

DEG = 180.0 / math.pi
POLE_COLOURS = {"p_x": "tab:red", "p_y": "tab:green", "p_z": "tab:blue"}


class MissingData(Exception):
    pass


def dataset(f, path):
    if path not in f:
        raise MissingData(f"{f.filename}: dataset '{path}' is missing (expected by the report)")
    return f[path][()]


class Figures:
    def __init__(self, out_dir, dpi, svg):
        self.out_dir, self.dpi, self.svg, self.made = out_dir, dpi, svg, []

    def save(self, fig, name, caption):
        png = os.path.join(self.out_dir, name + ".png")
        fig.savefig(png, dpi=self.dpi, metadata={"Software": None})
        if self.svg:
            fig.savefig(os.path.join(self.out_dir, name + ".svg"), metadata={"Date": None})
        plt.close(fig)
        self.made.append((name + ".png", caption))


def body_projections(figs, path):
    with h5py.File(path, "r") as f:
        centre = dataset(f, "spheres/position")
        radius = dataset(f, "spheres/radius")
        markers = dataset(f, "markers/index")
        sigma = float(dataset(f, "mass_properties/shape_factor"))
        semi_axes = dataset(f, "shape/semi_axes")
    sizes = np.unique(radius)
    # a few sizes (the bimodal model's two, paper Fig. 5) get a colour each; a continuum stays grey
    shade = {s: c for s, c in zip(sizes[::-1], ["tan", "khaki", "wheat"])} if len(sizes) <= 3 else {}
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.2))
    for ax, (i, j, label) in zip(axes, [(0, 1, "x-y"), (0, 2, "x-z"), (1, 2, "y-z")]):
        order = np.argsort(centre[:, 3 - i - j])  # far spheres first
        ax.add_patch(Ellipse((0, 0), 2 * semi_axes[i], 2 * semi_axes[j], facecolor="0.92", edgecolor="0.6", zorder=0))
        ax.add_collection(PatchCollection([Circle((centre[k, i], centre[k, j]), radius[k]) for k in order],
                                          facecolor=[shade.get(radius[k], "0.75") for k in order],
                                          edgecolor="0.35", linewidth=0.3))
        ax.add_collection(PatchCollection([Circle((centre[k, i], centre[k, j]), radius[k]) for k in markers],
                                          facecolor="tab:red", edgecolor="k", linewidth=0.6, zorder=5))
        lim = 1.15 * max(np.abs(centre).max() + radius.max(), semi_axes.max())
        ax.set(xlim=(-lim, lim), ylim=(-lim, lim), aspect="equal", title=f"{label} projection",
               xlabel="xyz"[i] + " [m]", ylabel="xyz"[j] + " [m]")
    counts = ", ".join(f"{np.count_nonzero(radius == s)} × {s:.3g} m" for s in sizes[::-1]) if shade else ""
    fig.suptitle(f"Body model: {len(radius)} spheres{' (' + counts + ')' if counts else ''}, shape factor "
                 f"σ = {sigma:.4f}; the ellipsoid in light grey, markers in red")
    fig.tight_layout()
    figs.save(fig, "body-projections", "Body model in three projections with the attitude markers (paper Figs. 4-5)")


def forcing_figures(figs, path, scene):
    """The forcing's figures, each titled with its scene (trajectory, perigee) and, for a site, the site."""
    with h5py.File(path, "r") as f:
        t = dataset(f, "time_from_perigee") / 60.0
        distance = dataset(f, "planet_distance")
        poles = {p: dataset(f, f"poles/{p}/delta_slope") * DEG for p in POLE_COLOURS}
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for p, dtheta in poles.items():
            ax.plot(t, dtheta, color=POLE_COLOURS[p], label=p)
        ax.set(xlabel="time from perigee [min]", ylabel="Δθ [°]", title=f"Slope-angle change at the poles; {scene}")
        ax.axvline(0, color="0.6", lw=0.8)
        ax.legend()
        twin = ax.twinx()
        twin.plot(t, distance / EARTH_RADIUS_M, color="0.5", ls="--", lw=0.8)
        twin.set_ylabel("planet distance [R_E]", color="0.4")
        fig.tight_layout()
        figs.save(fig, "forcing-poles-delta-slope", f"Δθ(t) at p_x, p_y, p_z, dashed: the planet distance; {scene} "
                  "(paper Fig. 11)")
        lon = dataset(f, "map/longitude") * DEG
        lat = dataset(f, "map/latitude") * DEG
        for name, title, caption in [
                ("delta_slope_perigee", "Δθ at perigee [°]", "Surface map of Δθ at perigee (paper Fig. 10)"),
                ("max_abs_delta_slope", "max |Δθ| over the encounter [°]", "Surface map of the largest |Δθ|"),
                ("start_slope", "θ₀ at the start of the record [°]",
                 "Surface map of the start slope θ₀: how level the ground is; for a sphere model, away from the "
                 "poles most of it is the lattice's noise (docs/forcing.md)")]:
            grid = dataset(f, f"map/{name}") * DEG
            fig, ax = plt.subplots(figsize=(8, 4.2))
            lim = np.abs(grid).max() or 1.0
            mesh = ax.pcolormesh(lon, lat, grid, shading="nearest", cmap="RdBu_r" if "perigee" in name else "viridis",
                                 vmin=-lim if "perigee" in name else 0, vmax=lim)
            fig.colorbar(mesh, ax=ax, label=title)
            ax.set(xlabel="longitude [°]", ylabel="latitude [°]", title=f"{title}; {scene}", aspect="equal")
            fig.tight_layout()
            figs.save(fig, "forcing-map-" + name.replace("_", "-"), f"{caption}; {scene}")
        for key in f["sites"]:
            site = f["sites"][key]
            name = site["name"][()].decode() if isinstance(site["name"][()], bytes) else str(site["name"][()])
            fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
            axes[0].plot(t, dataset(f, f"sites/{key}/magnitude") * 1e6)
            axes[0].set_ylabel("F [µm/s²]")
            axes[1].plot(t, dataset(f, f"sites/{key}/slope") * DEG)
            axes[1].set_ylabel("θ [°]")
            axes[2].plot(t, dataset(f, f"sites/{key}/deflection") * DEG)
            axes[2].set(ylabel="α [°]", xlabel="time from perigee [min]")
            axes[0].set_title(f"Effective gravity at {name}: magnitude, slope, deflection; {scene}")
            fig.tight_layout()
            figs.save(fig, f"forcing-site-{key}", f"F, θ, α against time at {name}; {scene} (paper Fig. 7's quantities)")


def sandpile_figures(figs, piles):
    """Side view of each pile (paper Fig. 1), drawn by scripts/sandpile_side_view.py."""
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    from sandpile_side_view import draw_side_view
    for tag, path in piles:
        with h5py.File(path, "r") as f:
            material = text(dataset(f, "material/name"))
            grains = int(dataset(f, "summary/free_grains"))
            slope = float(dataset(f, "summary/slope_angle_deg"))
        name = "sandpile-" + "".join(c if c.isalnum() else "-" for c in tag).strip("-")
        tagged = f" [{tag}]" if informative(tag) else ""
        figs.save(draw_side_view(path), name, f"The settled {material} sandpile of {grains} grains{tagged} from the "
                  f"side: slope angle {slope:.1f}° (paper Fig. 1)")


def label_events(ax, analysis_path):
    """Numbers each kinetic-energy event of an avalanche analysis at its peak (paper Figs. 12-13);
    returns how many it numbered."""
    with h5py.File(analysis_path, "r") as f:
        times = dataset(f, "events/peak_forcing_time") / 60.0
        peaks = dataset(f, "events/peak_kinetic_energy")
    for k, (t, e) in enumerate(zip(times, peaks)):
        ax.annotate(str(k), (t, e), xytext=(0, 4), textcoords="offset points", ha="center", fontsize=7)
    return len(times)


def material_of(tag):
    """The material=... of a run's tag ("" when it names none): the panel it is drawn in."""
    for part in tag.split(","):
        if part.startswith("material="):
            return part.split("=", 1)[1]
    return ""


def awake(energy):
    """The kinetic energy where the pile was integrated; NaN where it slept (quiescence records 0
    there), so a nap is a gap in the curve, not a plunge to the axis."""
    return np.where(energy > 0, energy, np.nan)


def draw_reference(ax, ref_path, colour, label):
    with h5py.File(ref_path, "r") as f:
        # its forcing is held at the window start, so its forcing time does not advance:
        # drawn against the time the flyby run would have reached, window start + elapsed
        hold = float(dataset(f, "window/hold"))
        elapsed = dataset(f, "series/time") - hold
        t = (float(dataset(f, "window/start_time")) + elapsed) / 60.0
        energy = dataset(f, "series/kinetic_translational") + dataset(f, "series/kinetic_rotational")
        in_window = elapsed >= 0
        ax.semilogy(t[in_window], awake(energy[in_window]), color=colour, lw=0.7, ls="--", label=f"{label} (no flyby)")


def local_energy_figure(figs, runs, references, analyses, sandpiles, scene):
    """Total kinetic energy against time from perigee with the planet distance, one panel per
    material (paper Figs. 13-14: one per sandpile), one colour per run, the events of its avalanche
    analysis (same tag) numbered at their peaks; naps (quiescence) are gaps. The caption names only
    what is drawn."""
    materials = sorted({material_of(tag) for tag, _ in runs})
    fig, axes = plt.subplots(len(materials), 1, figsize=(8.5, 2.2 + 2.6 * len(materials)), sharex=True, squeeze=False)
    panel = {m: axes[k, 0] for k, m in enumerate(materials)}
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    drawn_references = numbered_events = naps = 0
    for k, (tag, path) in enumerate(runs):
        ax, colour = panel[material_of(tag)], colours[k % len(colours)]
        label = run_label(tag, path, sandpiles)
        with h5py.File(path, "r") as f:
            t = dataset(f, "series/forcing_time") / 60.0
            energy = dataset(f, "series/kinetic_translational") + dataset(f, "series/kinetic_rotational")
            in_window = dataset(f, "series/time") >= float(dataset(f, "window/hold"))
            naps += int(np.count_nonzero(energy[in_window] <= 0) > 0)
            ax.semilogy(t[in_window], awake(energy[in_window]), color=colour, lw=0.9, label=label)
            if not hasattr(ax, "distance_drawn"):
                ax.distance_drawn = True
                twin = ax.twinx()
                twin.plot(t[in_window], dataset(f, "series/planet_distance")[in_window] / EARTH_RADIUS_M, color="0.6",
                          ls=":", lw=0.8)
                twin.set_ylabel("planet distance [R_E]", color="0.45")
        for analysis_tag, analysis_path in analyses:
            if analysis_tag == tag:
                numbered_events += label_events(ax, analysis_path)
        for ref_tag, ref_path in references:
            if ref_tag == tag:
                drawn_references += 1
                draw_reference(ax, ref_path, colour, label)
    for m, ax in panel.items():
        ax.axvline(0, color="0.6", lw=0.8)
        ax.set(ylabel="kinetic energy [J]", title=m.replace("_", " ") if m else None)
        ax.legend(fontsize=6.5, loc="upper left")
    axes[-1, 0].set_xlabel("time from perigee [min]")
    fig.suptitle(f"Kinetic energy of the sandpiles through the encounter; {scene}", fontsize=10)
    fig.tight_layout()
    parts = ["Total kinetic energy against time from perigee" + (", one panel per material" if len(materials) > 1 else ""),
             "dotted: the planet distance"]
    if naps:
        parts.append("gaps: the pile asleep (quiescence), not integrated")
    if drawn_references:
        parts.append("dashed: the reference run without flyby")
    if analyses:
        parts.append(f"numbers: the {numbered_events} events found by the avalanche analysis" if numbered_events
                     else "the avalanche analysis found no event")
    figs.save(fig, "local-kinetic-energy", "; ".join(parts) + f"; {scene} (paper Figs. 12-13)")


def displaced_grain_views(figs, runs, analyses, sandpiles):
    """Top and side views of each pile at the window's start, the grains its avalanche analysis
    found displaced coloured by event (grey circles: the rest; black: displaced over the encounter
    outside any event) and drawn again, hollow, where they are at the window's end, with the
    outline before and after (paper Fig. 12: displaced grains highlighted; Figs. 13-14: outlines)."""
    by_tag = dict(runs)
    for tag, analysis_path in analyses:
        if tag not in by_tag:
            continue
        with h5py.File(analysis_path, "r") as a:
            first_snapshot, last_snapshot = (int(v) for v in dataset(a, "encounter/snapshots")[:2])
            event_of = dict(zip(dataset(a, "event_grains/grain_id"), dataset(a, "event_grains/event")))
            moved = set(dataset(a, "encounter/grain_id"))
            axis = dataset(a, "shape/axis")
            r_bins = dataset(a, "shape/profile_radius")
            height = {"before": dataset(a, "shape/height_before"), "after": dataset(a, "shape/height_after")}
            outline = {"before": float(a["summary/outline_radius_before"][()]),
                       "after": float(a["summary/outline_radius_after"][()])}
        with h5py.File(by_tag[tag], "r") as f:
            free = dataset(f, "grains/fixed") == 0
            all_position = dataset(f, f"snapshots/{first_snapshot:06d}/position")
            all_radius = dataset(f, "grains/radius")
            ids, radius, position = dataset(f, "grains/id")[free], all_radius[free], all_position[free]
            end_position = dataset(f, f"snapshots/{last_snapshot:06d}/position")[free]
            # h(r) is measured from the floor's mean top (the avalanche stage's convention)
            floor_top = float(np.mean(all_position[~free, 2] + all_radius[~free])) if np.any(~free) else 0.0
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]

        def colour(grain_id):
            if grain_id in event_of:
                return colours[int(event_of[grain_id]) % len(colours)]
            return "black" if grain_id in moved else "0.85"

        fig, (top, side) = plt.subplots(1, 2, figsize=(10, 4.2), gridspec_kw={"width_ratios": [1, 1.4]})
        for ax, (u, v) in ((top, (0, 1)), (side, (0, 2))):
            order = np.argsort(position[:, 1 if v == 2 else 2])  # back to front
            patches = [Circle((position[i, u], position[i, v]), radius[i]) for i in order]
            ax.add_collection(PatchCollection(patches, facecolor=[colour(ids[i]) for i in order],
                                              edgecolor="0.3", linewidth=0.15))
            moved_now = [i for i in range(len(ids)) if ids[i] in moved or ids[i] in event_of]
            ax.add_collection(PatchCollection([Circle((end_position[i, u], end_position[i, v]), radius[i])
                                               for i in moved_now], facecolor="none",
                                              edgecolor=[colour(ids[i]) for i in moved_now], linewidth=0.8))
            ax.set_aspect("equal")
            ax.autoscale_view()
        for when, style in (("before", "-"), ("after", "--")):
            top.add_patch(Circle(tuple(axis[:2]), outline[when], fill=False, ls=style, color="tab:red", lw=0.8))
            side.plot(axis[0] + r_bins, floor_top + height[when], style, color="tab:red", lw=0.8, label=f"h(r) {when}")
        top.set(xlabel="x [m]", ylabel="y [m]", title="top")
        side.set(xlabel="x [m]", ylabel="z [m]", title="side (right: the height profile h(r))")
        side.legend(fontsize=7)
        label = run_label(tag, by_tag[tag], sandpiles)
        if event_of:
            shown = "displaced grains coloured by event (black: displaced outside any event)"
        elif moved:
            shown = f"{len(moved)} grains displaced, none in an event: drawn black"
        else:
            shown = "no grain displaced over the encounter: every grain grey"
        fig.suptitle(f"{label}: {shown}", fontsize=10)
        fig.tight_layout()
        name = "displaced-grains-" + "".join(c if c.isalnum() else "-" for c in tag).strip("-")
        hollow = " (hollow: where they are at its end)" if event_of or moved else ""
        figs.save(fig, name, f"{label}: top and side views at the window's start, {shown}{hollow}, outline (top) and "
                  "height profile (side) before (solid) and after (dashed) (paper Fig. 12; outlines as in "
                  "Figs. 13-14)")


def length_unit(largest_m):
    """(unit, metres per unit) that writes `largest_m` with a few digits: the changes of a quiet
    pile are nanometres, of a slumping one centimetres."""
    for unit, scale in (("cm", 1e-2), ("mm", 1e-3), ("µm", 1e-6), ("nm", 1e-9)):
        if largest_m >= scale:
            return unit, scale
    return "nm", 1e-9


def avalanche_figures(figs, analyses, runs, sandpiles):
    """Height profile before and after, with the events and the classification (paper Figs. 13-14)."""
    by_tag = dict(runs)
    for tag, path in analyses:
        with h5py.File(path, "r") as f:
            r = dataset(f, "shape/profile_radius")
            before, after = dataset(f, "shape/height_before"), dataset(f, "shape/height_after")
            summary = {k: float(f["summary"][k][()]) for k in f["summary"]}
            label = text(dataset(f, "classification"))
        scene = run_label(tag, by_tag[tag], sandpiles) if tag in by_tag else tag
        fig, axes = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
        axes[0].plot(r * 100, before * 100, color="0.3", label="before")
        axes[0].plot(r * 100, after * 100, color="tab:red", ls="--", label="after")
        axes[0].set_title(f"{scene}: {label}; {int(summary['event_count'])} events, "
                          f"{int(summary['displaced_grains'])} grains displaced, largest "
                          f"{summary['max_displacement_over_radius']:.2g} radii", fontsize=9)
        axes[0].set(ylabel="h [cm]")
        axes[0].legend(fontsize=8)
        change = after - before
        unit, scale = length_unit(float(np.max(np.abs(change))) if len(change) else 0.0)
        axes[1].plot(r * 100, change / scale, color="tab:red")
        axes[1].axhline(0, color="0.6", lw=0.8)
        axes[1].ticklabel_format(axis="y", useOffset=False, style="plain")
        axes[1].set(xlabel="distance from the pile axis [cm]", ylabel=f"Δh [{unit}]")
        fig.tight_layout()
        name = "avalanche-profile-" + "".join(c if c.isalnum() else "-" for c in tag).strip("-")
        figs.save(fig, name, f"{scene}: pile height profile before (solid) and after (dashed) the encounter, and "
                  f"their difference Δh in {unit} (paper Figs. 13-14)")


def reshape_figure(figs, runs):
    """Largest net change of the shape factor against bulk density, one line per body model and
    material, the runs without planet (no_flyby) as the resolution floor, and the densities whose
    fluid Roche limit equals the perigee distance marked (paper Fig. 6)."""
    series = {}
    for tag, path in runs:
        with h5py.File(path, "r") as f:
            summary = {k: float(f["summary"][k][()]) for k in f["summary"]}
            params = text(f.attrs.get("parameters_yaml", b""))
        material = next((line.split(":")[1].split("#")[0].strip() for line in params.splitlines()
                         if line.startswith("material:")), "?")
        key = (f"{material}, {int(summary['boulders'])} boulders", summary["perigee_distance_planet_radii"])
        reference = summary["no_flyby"] > 0.5
        series.setdefault(key, {True: [], False: []})[reference].append(
            (summary["bulk_density"] / 1000, summary["delta_sigma_over_sigma"], summary["holds_shape"] > 0.5))
    if not series:
        raise MissingData("reshape: no runs given")
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, ((label, perigee), points) in enumerate(sorted(series.items())):
        colour = colours[k % len(colours)]
        for reference, style in ((False, "-o"), (True, ":x")):
            held = sorted((rho, d) for rho, d, holds in points[reference] if holds)
            if held:
                ax.semilogy(*zip(*held), style, color=colour, ms=4, lw=1,
                            label=f"{label} at {perigee:g} R_E" + (" (no flyby)" if reference else ""))
    planet_density = 5513.0  # kg/m^3, from GM and the planet radius (docs/reshape.md)
    densities = [rho for points in series.values() for run in points.values() for rho, _, _ in run]
    top = 1.1 * max(densities)
    for perigee in sorted({p for _, p in series}):
        rho_roche = planet_density * (2.44 / perigee) ** 3 / 1000  # fluid Roche limit d = 2.44 R (ρ_P/ρ)^(1/3)
        if rho_roche > top:
            continue  # denser than every pile drawn: the whole axis lies inside this limit
        ax.axvline(rho_roche, color="0.5", ls="--", lw=0.8)
        ax.annotate(f"Roche limit = {perigee:g} R_E", (rho_roche, 0.98), xycoords=("data", "axes fraction"),
                    rotation=90, va="top", ha="right", fontsize=7, color="0.4")
    ax.set(xlabel="bulk density [g/cm³]", ylabel="max |Δσ|/σ", title="Shape change of the rubble pile (paper Fig. 6)",
           xlim=(0, top))
    ax.legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    figs.save(fig, "reshape-shape-change",
              "Largest net change of the shape factor against bulk density; dotted: the same pile without the "
              "planet (the resolution floor); dashed: density whose fluid Roche limit is the perigee (paper Fig. 6)")


def work_precision_figures(figs, campaigns):
    """Error against run time (work-precision) from a study's campaign table: one figure per stage
    whose run time varies across the campaign's rows, each of its error estimates (the columns that
    are not /summary values) against the stage's run time, the points labelled by the axis values and
    joined in the campaign's row order (the path of the study's parameter)."""
    for tag, path in campaigns:
        with h5py.File(path, "r") as f:
            axes = {name: [text(v) for v in f["axes"][name][()]] for name in f["axes"]}
            for stage in f["stages"]:
                group = f["stages"][stage]
                wall = group["wall_time_s"][()]
                if len(set(np.round(wall, 6))) < 2:
                    continue  # the same instance serves every row: nothing varies
                columns = {f'{name} [{text(group["values"][name].attrs.get("column_unit", ""))}]':
                           group["values"][name][()] for name in group["values"] if not name.startswith("summary.")}
                columns = {n: v for n, v in columns.items() if np.all(np.isfinite(v)) and np.any(v > 0)
                           and len(set(v)) > 1}
                if not columns:
                    continue
                labels = [",".join(axes[a][row] for a in axes) for row in range(len(wall))]
                fig, ax = plt.subplots(figsize=(7.5, 4.8))
                order = np.arange(len(wall))  # the points joined in the study's (matrix) order
                for name, values in sorted(columns.items()):
                    ax.loglog(wall[order], np.maximum(values[order], 1e-300), "-o", ms=3, lw=1, label=name)
                for row in range(len(wall)):
                    ax.annotate(labels[row], (wall[row], max(max(v[row] for v in columns.values()), 1e-300)),
                                fontsize=6, xytext=(2, 2), textcoords="offset points", color="0.35")
                ax.set(xlabel=f"{stage} run time [s]", ylabel="error estimate",
                       title=f"{tag}: {stage}, error against run time ({', '.join(axes)})")
                ax.legend(fontsize=6)
                fig.tight_layout()
                name = "work-precision-" + "".join(c if c.isalnum() else "-" for c in f"{tag}-{stage}").strip("-")
                figs.save(fig, name, f"{tag}: error estimates of {stage} against its run time, one point per "
                          f"value of {', '.join(axes)} (work-precision)")


def event_column(f):
    """The column a campaign_stats artifact counted events by (its parameters), for titles."""
    for line in text(f.attrs.get("parameters_yaml", "")).splitlines():
        if line.startswith("event_column:"):
            return line.split(":", 1)[1].split("#")[0].strip()
    return "event column"


def rests_on(f):
    """'N of M planned runs' (or 'N runs') of a campaign_stats artifact, for captions."""
    runs = int(dataset(f, "/summary/runs"))
    planned = float(dataset(f, "/summary/planned_runs"))
    return f"{runs} of {int(planned)} planned runs" if np.isfinite(planned) else f"{runs} runs"


def forest_plot(figs, tag, f):
    """Each group's event probability with its interval (a forest plot)."""
    names = [text(n) for n in dataset(f, "/groups/name")]
    p, low, high = (dataset(f, f"/groups/{k}") for k in ("probability", "low", "high"))
    events, runs = dataset(f, "/groups/events"), dataset(f, "/groups/runs")
    fig, ax = plt.subplots(figsize=(7.5, 0.6 * len(names) + 1.8))
    y = np.arange(len(names))[::-1]
    ax.errorbar(p, y, xerr=[p - low, high - p], fmt="o", color="k", capsize=4)
    for yi, pi, k, n in zip(y, p, events, runs):
        ax.annotate(f"{int(k)}/{int(n)}", (pi, yi), xytext=(0, 7), textcoords="offset points", ha="center",
                    fontsize=8)
    ax.set_yticks(y, names)
    ax.set(xlim=(-0.02, 1.02), ylim=(-0.7, len(names) - 0.3),
           xlabel=f"probability that a run has an event\n({event_column(f)} above the stage's threshold)")
    ax.set_title(f"{tag}: event probability per group ({rests_on(f)})", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    figs.save(fig, f"forest-{tag}", f"{tag}: the probability that a run has an event beyond its reference, per "
              f"group, with its Wilson interval (the stage's confidence), on {rests_on(f)}")


def heat_map(figs, tag, f):
    """The event column of every run: rows the combinations of the other axes, columns the axis with
    the most values (the trajectory in the 2029 campaign); a blank cell has no finished run."""
    axes = {name: [text(v) for v in f["runs/axes"][name][()]] for name in f["runs/axes"]}
    value = dataset(f, "/runs/event_value")
    if not axes or value.size == 0:
        return
    column_axis = "trajectory" if "trajectory" in axes else max(axes, key=lambda a: len(set(axes[a])))
    row_axes = [a for a in axes if a != column_axis]

    def ordered(values):
        return sorted(set(values), key=lambda v: (float(v), v) if v.replace(".", "", 1).isdigit() else (math.inf, v))

    columns = ordered(axes[column_axis])
    row_keys = sorted(set(tuple(axes[a][i] for a in row_axes) for i in range(value.size)))
    grid = np.full((len(row_keys), len(columns)), np.nan)
    for i in range(value.size):
        grid[row_keys.index(tuple(axes[a][i] for a in row_axes)), columns.index(axes[column_axis][i])] = value[i]
    fig, ax = plt.subplots(figsize=(0.45 * len(columns) + 3.2, 0.32 * len(row_keys) + 1.6))
    image = ax.imshow(np.ma.masked_invalid(grid), cmap="viridis", aspect="auto",
                      vmin=0, vmax=max(1.0, np.nanmax(grid) if np.isfinite(grid).any() else 1.0))
    for r in range(grid.shape[0]):
        for c in range(grid.shape[1]):
            if np.isfinite(grid[r, c]):
                ax.text(c, r, f"{grid[r, c]:g}", ha="center", va="center", fontsize=7,
                        color="w" if grid[r, c] < 0.6 * image.get_clim()[1] else "k")
    ax.set_xticks(range(len(columns)), columns)
    ax.set_yticks(range(len(row_keys)), [", ".join(k) for k in row_keys], fontsize=7)
    ax.set(xlabel=column_axis, title=f"{tag}: {event_column(f)} per run ({rests_on(f)})")
    fig.colorbar(image, ax=ax, label=event_column(f))
    fig.tight_layout()
    figs.save(fig, f"heat-map-{tag}", f"{tag}: {event_column(f)} of each run ({', '.join(row_axes)} by "
              f"{column_axis}); blank: no finished run; {rests_on(f)}")


def campaign_stats_figures(figs, stats):
    for tag, path in stats:
        with h5py.File(path, "r") as f:
            forest_plot(figs, tag, f)
            heat_map(figs, tag, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--body")
    ap.add_argument("--flyby")
    ap.add_argument("--forcing")
    for many in ("sandpile", "local", "reference", "avalanche", "reshape", "campaign", "campaign_stats"):
        ap.add_argument(f"--{many}", nargs=2, action="append", default=[], metavar=("TAG", "PATH"))
    ap.add_argument("--title", default="tidepile report")
    ap.add_argument("--generated", default="", help="when the run was made (for the index), e.g. an ISO date")
    ap.add_argument("--dpi", type=int, default=100)
    ap.add_argument("--svg", action="store_true")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    figs = Figures(args.out_dir, args.dpi, args.svg)
    try:
        if args.body:
            body_projections(figs, args.body)
        scene = flyby_scene(args.flyby, args.forcing) or "flyby not given"
        if args.forcing:
            forcing_figures(figs, args.forcing, scene)
        if args.sandpile:
            sandpile_figures(figs, args.sandpile)
        if args.local:
            local_energy_figure(figs, args.local, args.reference, args.avalanche, args.sandpile, scene)
        if args.avalanche:
            avalanche_figures(figs, args.avalanche, args.local, args.sandpile)
            displaced_grain_views(figs, args.local, args.avalanche, args.sandpile)
        if args.reshape:
            reshape_figure(figs, args.reshape)
        if args.campaign:
            work_precision_figures(figs, args.campaign)
        if args.campaign_stats:
            campaign_stats_figures(figs, args.campaign_stats)
        write_index(os.path.join(args.out_dir, "index.html"), args.title, figs.made, args, args.generated)
    except MissingData as e:
        print(e, file=sys.stderr)
        return 2
    for name, caption in figs.made:
        print(f"{name}\t{caption}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
