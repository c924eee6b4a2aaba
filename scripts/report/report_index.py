"""The report's index page (issue 30, item 8): the scene each figure shows, the run compared with
the paper (generated from the artifacts, each statement beside the paper's own words and where
they are), the figures with their captions, and the provenance of every artifact drawn.

The paper: Yu, Richardson, Michel, Schwartz & Ballouz (Icarus 2014), ../shared/paper in the
development tree; sections and figures are cited as the paper numbers them."""
import html
import math

import h5py
import numpy as np

DEG = 180.0 / math.pi
EARTH_RADIUS_M = 6.371e6  # the flyby's default planet_radius (SPEC §3)
# paper §3.2: "The most perturbed pole is p_y on the medium axis, which gains the largest slope angle
# change for most cases, except in trajectories {3,4,9,10}" (Fig. 11)
TRAJECTORIES_WHERE_P_Y_IS_NOT_FIRST = {3, 4, 9, 10}


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def parameter(f, name):
    """One value of an artifact's recorded parameters (the YAML block, comments stripped)."""
    for line in text(f.attrs.get("parameters_yaml", "")).splitlines():
        key, _, rest = line.partition(":")
        if key.strip() == name:
            return rest.split("#")[0].strip()
    return None


# --- the scene --------------------------------------------------------------------------------

def flyby_scene(flyby_path, forcing_path):
    """'trajectory 6, perigee 5.60 R_E' from the flyby (its trajectory) and the forcing (its
    closest planet distance); either may be missing."""
    parts = []
    if flyby_path:
        with h5py.File(flyby_path, "r") as f:
            number = int(f["trajectory/number"][()]) if "trajectory/number" in f else 0
            parts.append(f"trajectory {number}" if number > 0 else "explicit attitude")
    if forcing_path:
        with h5py.File(forcing_path, "r") as f:
            parts.append(f"perigee {f['planet_distance'][()].min() / EARTH_RADIUS_M:.2f} R_E")
    return ", ".join(parts)


def pile_material(tag, sandpiles):
    """The material of the pile a run of this tag started from: the sandpile of the same tag, or
    the only one given; None when that cannot be told."""
    path = dict(sandpiles).get(tag) or (sandpiles[0][1] if len(sandpiles) == 1 else None)
    if not path:
        return None
    with h5py.File(path, "r") as f:
        return text(f["material/name"][()]) if "material/name" in f else None


def pile_scene(tag, local_path, sandpiles):
    """'glass_beads pile of 200 grains at p_y' from a local run's parameters and grains and its
    sandpile's material."""
    with h5py.File(local_path, "r") as f:
        site = parameter(f, "site") or "?"
        free = int(np.count_nonzero(f["grains/fixed"][()] == 0)) if "grains/fixed" in f else None
        reference = parameter(f, "no_flyby") == "true"
    material = pile_material(tag, sandpiles)
    pile = f"{material} pile" if material else "pile"
    grains = f" of {free} grains" if free is not None else ""
    return f"{pile}{grains} at {site}" + (" without flyby" if reference else "")


def informative(tag):
    """A gathered input's tag says something when it names a matrix point (axis=value)."""
    return "=" in tag


def run_label(tag, local_path, sandpiles):
    return pile_scene(tag, local_path, sandpiles) + (f" [{tag}]" if informative(tag) else "")


# --- compared with the paper ------------------------------------------------------------------

def pole_statements(forcing_path, trajectory):
    with h5py.File(forcing_path, "r") as f:
        poles = [p for p in ("p_x", "p_y", "p_z") if f"summary/{p}/max_abs_delta_slope" in f]
        largest = {p: float(f[f"summary/{p}/max_abs_delta_slope"][()]) * DEG for p in poles}
        strong_min = {p: float(f[f"summary/{p}/strong_duration"][()]) / 60 for p in poles}
        overall = float(f["summary/max_abs_delta_slope"][()]) * DEG
        start = {}
        for key in f["sites"]:
            if "slope" in f["sites"][key]:
                start[text(f["sites"][key]["name"][()])] = float(f["sites"][key]["slope"][0]) * DEG
    out = [("the largest slope-angle change anywhere on the surface is "
            f"{overall:.2f}°", "“the largest perturbation on slope angle is less than 2°” (§3.2, Fig. 9)",
            overall < 2.0)]
    if len(poles) == 3:
        ranking = sorted(poles, key=lambda p: -largest[p])
        said = ", ".join(f"{p} {largest[p]:.3f}°" for p in ranking)
        expect_p_y = trajectory not in TRAJECTORIES_WHERE_P_Y_IS_NOT_FIRST if trajectory else None
        verdict = None if expect_p_y is None else (ranking[0] == "p_y") == expect_p_y
        out.append((f"the poles ranked by their largest |Δθ|: {said}",
                    "“The most perturbed pole is p_y on the medium axis, which gains the largest slope angle change "
                    "for most cases, except in trajectories {3,4,9,10}” (§3.2, Fig. 11)", verdict))
        out.append(("the force stays above 90% of its peak for "
                    + ", ".join(f"{strong_min[p]:.0f} min at {p}" for p in poles),
                    "“the duration of strong perturbation … is tens of minutes long” (§3.2)",
                    all(10 <= m < 100 for m in strong_min.values())))
    if start:
        said = ", ".join(f"{name} {theta:.3f}°" for name, theta in start.items())
        out.append((f"the start slope θ₀ at the sites is {said}",
                    "“the effective gravity slope angle is near zero at these locations” (§3.2, of the poles)",
                    # "near zero" as SPEC §3 reads it for a level site: a start slope of at most ~0.2°
                    all(abs(t) < 0.2 for t in start.values())))
    return out


# paper §3.3, per material at the 2029 encounter: its words, and the classification
# (docs/avalanche.md: none, local_slides, avalanche) that agrees with them
PAPER_MATERIAL_WORDS = {
    "gravel": ("“for the ‘gravel’ sandpile, no disturbances were detected for any location and any orientation "
               "due to the large μ_S” (§3.3)", {"none"}),
    "glass_beads": ("“for the ‘glass beads’ sandpile, some small-scale avalanches can always be triggered” (§3.3)",
                    {"local_slides"}),
    "smooth": ("“for the ‘smooth’ sandpile, surface particles can feel the tidal perturbation and show slight "
               "sloshing, but no visible avalanches eventually resulted” (§3.3)", {"none", "local_slides"}),
}


def avalanche_statements(tag, analysis_path, local_path, sandpiles):
    with h5py.File(analysis_path, "r") as a:
        s = {k: float(a["summary"][k][()]) for k in a["summary"]}
        label = text(a["classification"][()])
    material = pile_material(tag, sandpiles)
    scene = run_label(tag, local_path, sandpiles)
    out = [(f"{scene}: largest displacement {s['max_displacement_over_radius']:.2g} grain radii",
            "“the maximum displacement of a given particle is less than 0.8 times its radius” (§3.3)",
            s["max_displacement_over_radius"] < 0.8)]
    if material in PAPER_MATERIAL_WORDS:
        words, agreeing = PAPER_MATERIAL_WORDS[material]
        out.append((f"{scene}: classified {label}; {int(s['event_count'])} events, {int(s['displaced_grains'])} "
                    f"grains displaced, peak kinetic energy {s['peak_kinetic_energy']:.2g} J", words,
                    label in agreeing))
    return out


def comparison_html(statements, caveats):
    rows = []
    for ours, theirs, verdict in statements:
        mark = {True: "agrees", False: "differs", None: "compare"}[verdict]
        rows.append(f"<tr class={mark}><td>{html.escape(ours)}</td><td>{html.escape(theirs)}</td>"
                    f"<td>{mark}</td></tr>")
    notes = "".join(f"<li>{html.escape(c)}</li>" for c in caveats)
    return ("<h2 id=paper>Compared with the paper</h2>\n<p>Each line: this run's value, generated from its artifacts, "
            "beside the paper's words (Yu et al. 2014).</p>\n<table><tr><th>this run</th><th>the paper</th>"
            "<th></th></tr>\n" + "\n".join(rows) + "</table>\n" + (f"<ul>{notes}</ul>\n" if notes else ""))


def caveats_of(args):
    """Where this run's set-up is not the paper's, so that a difference can be read."""
    out = []
    for tag, path in args.local:
        with h5py.File(path, "r") as f:
            start = parameter(f, "start_distance")
            if start and float(start) < 18:
                out.append(f"{run_label(tag, path, args.sandpile)}: its window starts at {float(start):g} R_E, the paper's at 18 R_E "
                           "(“the start distance … was set to 18 R_E”, §3.3)")
    if args.flyby:
        with h5py.File(args.flyby, "r") as f:
            number = int(f["trajectory/number"][()]) if "trajectory/number" in f else 0
        if number not in (0, 2) and args.local:
            out.append(f"the piles fly trajectory {number}; the paper details trajectory 2 at p_y, “the case "
                       "suffering the strongest tidal perturbation” (§3.3)")
    return out


# --- provenance -------------------------------------------------------------------------------

def provenance_html(artifacts):
    """One row per artifact drawn: what made it, with what, how long it took and its errors."""
    rows = []
    for role, path in artifacts:
        with h5py.File(path, "r") as f:
            a = f.attrs
            errors = []
            if "error_estimates" in f:
                for name in f["error_estimates"]:
                    d = f["error_estimates"][name]
                    errors.append(f"{name} = {float(d[()]):.3g} {text(d.attrs.get('unit', ''))}")
            params = text(a.get("parameters_yaml", ""))
            inputs = text(a.get("input_hashes_yaml", ""))
            rows.append(
                f"<tr><td>{html.escape(role)}</td><td>{html.escape(text(a.get('producer', '?')))} "
                f"{html.escape(text(a.get('producer_version', '')))}</td>"
                f"<td>{float(a.get('wall_time_s', 0)):.1f} s on {int(a.get('threads', 1))} threads</td>"
                f"<td>{html.escape('; '.join(errors)) or '—'}</td>"
                f"<td><details><summary>parameters</summary><pre>{html.escape(params)}</pre></details>"
                f"<details><summary>inputs</summary><pre>{html.escape(inputs)}</pre></details></td></tr>")
    return ("<h2 id=provenance>Provenance</h2>\n<table><tr><th>artifact</th><th>made by</th><th>run time</th>"
            "<th>error estimates</th><th></th></tr>\n" + "\n".join(rows) + "</table>\n")


def artifacts_of(args):
    single = [(k, getattr(args, k)) for k in ("body", "flyby", "forcing") if getattr(args, k)]
    many = [(f"{k} {tag}", path) for k in ("sandpile", "local", "reference", "avalanche", "reshape", "campaign")
            for tag, path in getattr(args, k)]
    return single + many


def write_index(path, title, figures, args, generated_at):
    trajectory = None
    if args.flyby:
        with h5py.File(args.flyby, "r") as f:
            trajectory = int(f["trajectory/number"][()]) if "trajectory/number" in f else None
    statements = pole_statements(args.forcing, trajectory) if args.forcing else []
    by_tag = dict(args.local)
    for tag, analysis in args.avalanche:
        if tag in by_tag:
            statements += avalanche_statements(tag, analysis, by_tag[tag], args.sandpile)
    scene = flyby_scene(args.flyby, args.forcing)
    items = "\n".join(f'<figure><img src="{html.escape(n)}" alt="{html.escape(c)}"><figcaption>{html.escape(c)}'
                      f"</figcaption></figure>" for n, c in figures)
    style = ("body{font-family:sans-serif;max-width:70em;margin:auto}img{max-width:100%}table{border-collapse:"
             "collapse}td,th{border:1px solid #ccc;padding:.2em .4em;vertical-align:top;text-align:left}"
             "tr.agrees td:last-child{color:green}tr.differs td:last-child{color:#b00}")
    with open(path, "w") as out:
        out.write(f"<!doctype html><meta charset=utf-8><title>{html.escape(title)}</title><style>{style}</style>\n"
                  f"<h1>{html.escape(title)}</h1>\n<p>{html.escape(scene)}. Generated {html.escape(generated_at)} "
                  "from the artifacts listed under <a href=#provenance>Provenance</a>.</p>\n"
                  + (comparison_html(statements, caveats_of(args)) if statements else "")
                  + f"<h2>Figures</h2>\n{items}\n" + provenance_html(artifacts_of(args)))
