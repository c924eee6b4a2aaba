#!/usr/bin/env python3
"""Tables 2 and 3 of docs/reshape.md from the reshape workflows' campaign tables, beside the paper's.

    python3 scripts/reshape_tables.py .tidepile/runs/reshape-density/campaign.h5 \
                                      .tidepile/runs/reshape-perigee/campaign.h5 [--spin]
Either file may be missing or partial (a campaign still running): rows without a finished run
print "—". Needs h5py and numpy.
"""
import os
import sys

import h5py
import numpy as np

MATERIALS = ["gravel", "glass_beads", "smooth"]
MODELS = {"lattice": "unimodal", "bimodal": "bimodal"}
# Paper Table 2 (5.6 R_E) and Table 3 (2.4 g/cm³): max Δσ/σ; None where the paper prints "—".
PAPER_DENSITY = {
    (2400, "lattice"): (6.62e-5, 7.76e-5, 3.26e-5), (2400, "bimodal"): (8.36e-4, 6.00e-4, None),
    (2000, "lattice"): (5.19e-5, 8.84e-5, 8.67e-5), (2000, "bimodal"): (9.67e-4, 6.06e-4, None),
    (1500, "lattice"): (2.75e-5, 9.54e-5, 3.60e-5), (1500, "bimodal"): (4.73e-4, 3.51e-4, None),
    (1000, "lattice"): (1.88e-5, 4.95e-5, 4.68e-5), (1000, "bimodal"): (9.07e-4, 5.57e-4, None),
    (500, "lattice"): (1.99e-5, 1.45e-5, 2.16e-5), (500, "bimodal"): (2.82e-3, 2.31e-4, None),
    (100, "lattice"): (2.37e-2, 3.12e-3, 2.47e-2), (100, "bimodal"): (6.54e-2, 1.31e-1, None),
}
PAPER_PERIGEE = {
    (2.0, "lattice"): (1.45e-3, 1.42e-3, 5.62e-1), (2.0, "bimodal"): (4.48e-2, 7.95e-2, None),
    (4.0, "lattice"): (1.32e-4, 7.18e-4, 5.88e-4), (4.0, "bimodal"): (9.37e-4, 8.09e-4, None),
}


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def campaign(path):
    """{(axis values...): {column: value}} of the reshape and reference stages' finished rows."""
    if not os.path.exists(path):
        return {}
    rows = {}
    with h5py.File(path, "r") as f:
        axes = {a: [text(v) for v in f["axes"][a][()]] for a in f["axes"]}
        n = len(next(iter(axes.values())))
        # reshape-perigee.yaml has one stage per perigee (reshape_4, reference_4, ...): a "perigee" axis
        stages = {}
        for s in f["stages"]:
            kind, _, perigee = s.partition("_")
            if kind in ("reshape", "reference"):
                stages[s] = (kind, {"perigee": {"4": "4.0", "2": "2.0"}[perigee]} if perigee else {})
        for stage, (kind, extra) in stages.items():
            g = f["stages"][stage]
            status = [text(v) for v in g["status"][()]]
            for i in range(n):
                if status[i] not in ("ran", "cached"):
                    continue
                point = {a: axes[a][i] for a in axes} | extra
                row = rows.setdefault(tuple(sorted(point.items())), {})
                for name in g["values"]:
                    row[f"{kind}.{name}"] = g["values"][name][()][i]
                if kind == "reference":
                    row["tidal"] = tidal_part(path, point, stage.replace("reference", "reshape"), stage)
                row[f"{kind}.wall_time_s"] = g["wall_time_s"][()][i]
    return rows


def tidal_part(campaign_path, point, flyby_stage, reference_stage):
    """max_t |σ_flyby(t) − σ_reference(t)| / σ(start): the change with the isolated pile's own creep
    taken out sample by sample (both runs start from the same settled state and sample the same
    times). Meaningful where the pile deforms elastically; where boulders rearrange, the two runs'
    rearrangements differ and this is no cleaner than the plain maximum. None without both runs."""
    outputs = os.path.join(os.path.dirname(campaign_path), "outputs")
    name = ",".join(f"{a}={v}" for a, v in sorted(point.items()) if a != "perigee") + ".h5"
    paths = [os.path.join(outputs, stage, name) for stage in (flyby_stage, reference_stage)]
    if not all(os.path.exists(p) for p in paths):
        return None
    series = []
    for path in paths:
        with h5py.File(path, "r") as f:
            series.append(f["encounter/shape_factor"][()])
    if len(series[0]) == 0 or len(series[0]) != len(series[1]):
        return None
    return float(np.max(np.abs(series[0] - series[1])) / series[0][0])


def cell(row, material_paper):
    if row is None:
        return f"{fmt(material_paper)} / —"
    holds = row.get("reshape.summary.holds_shape", 1) > 0.5
    if not holds:
        return f"{fmt(material_paper)} / does not hold its shape"
    here = row.get("reshape.summary.delta_sigma_over_sigma", np.nan)
    floor = row.get("reference.summary.delta_sigma_over_sigma")
    final = row.get("reshape.summary.delta_sigma_over_sigma_final", np.nan)
    tidal = row.get("tidal")
    extra = (f" (final {final:.1e}" + (f", creep {floor:.1e}" if floor is not None else "")
             + (f", tidal {tidal:.1e}" if tidal is not None else "") + ")")
    # issue 38: a change counts as tidal when it is at least 10x the same pile's creep without the planet
    verdict = "" if floor is None else (f" {here / floor:.0f}× its creep" if here >= 10 * floor
                                        else f" *not resolved: {here / floor:.1f}× its creep*")
    return f"{fmt(material_paper)} / **{here:.2e}**{extra}{verdict}"


def fmt(v):
    return "—" if v is None else f"{v:.2e}"


def table(rows, paper, first_axis, first_label):
    print(f"| {first_label} | dispersion | gravel paper / here | glass beads paper / here | smooth paper / here |")
    print("|---|---|---|---|---|")
    for (value, model), papers in paper.items():
        cells = []
        for material, p in zip(MATERIALS, papers):
            want = {first_axis: value, "model": model, "material": material}
            row = None
            for key, r in rows.items():
                point = dict(key)
                if all(a in point and (float(point[a]) == float(v) if a == first_axis else point[a] == v)
                       for a, v in want.items()):
                    row = r
            cells.append(cell(row, p))
        print(f"| {value:g} | {MODELS[model]} | " + " | ".join(cells) + " |")


def spin_table(rows, first_axis, first_label):
    """Per finished run: the flexible pile's spin period change beside the rigid companion's, the
    companion's perigee attitude offset, the boulders that moved relative to their neighbours, the
    largest overlap and the run's wall time."""
    print(f"| {first_label} | dispersion | material | spin period change, pile | rigid companion | "
          "perigee attitude offset [deg] | boulders moved > 0.1 r | largest relative move [r] | largest overlap | "
          "wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    def order(item):
        point = dict(item[0])
        return (-float(point[first_axis]), point["model"] != "lattice", MATERIALS.index(point["material"]))
    for key, r in sorted(rows.items(), key=order):
        point = dict(key)
        if "reshape.summary.spin_period_change_relative" not in r:
            continue
        values = [r.get(f"reshape.summary.{c}", np.nan) for c in (
            "spin_period_change_relative", "rigid_spin_period_change_relative", "perigee_attitude_offset",
            "displaced_boulders", "max_relative_displacement_over_radius", "max_overlap")]
        if not np.isfinite(values[0]):
            continue
        print(f"| {float(point[first_axis]):g} | {MODELS[point['model']]} | {point['material']} | "
              f"{100 * values[0]:+.2g} % | {100 * values[1]:+.1e} % | {values[2]:.1e} | {values[3]:.0f} | "
              f"{values[4]:.2g} | {100 * values[5]:.2g} % | {r['reshape.wall_time_s']:.0f} |")


if __name__ == "__main__":
    density, perigee = sys.argv[1], sys.argv[2]
    print("Table 2 (5.6 R_E): max Δσ/σ, paper / this code\n")
    table(campaign(density), PAPER_DENSITY, "density", "ρ [kg/m³]")
    print("\nTable 3 (2.4 g/cm³): max Δσ/σ, paper / this code\n")
    table(campaign(perigee), PAPER_PERIGEE, "perigee", "perigee [R_E]")
    if "--spin" in sys.argv:
        print("\nSpin (5.6 R_E, by density)\n")
        spin_table(campaign(density), "density", "ρ [kg/m³]")
        print("\nSpin (2.4 g/cm³, by perigee)\n")
        spin_table(campaign(perigee), "perigee", "perigee [R_E]")
