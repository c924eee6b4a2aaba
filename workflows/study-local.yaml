# Work-precision of the local simulation (issue 11): how much of the encounter a run may leave
# out, and what its time step and critical speed cost. The quick workflow's 200-grain glass-bead
# pile at p_y, trajectory 2 (the strongest fiducial flyby), through three one-at-a-time axes:
#   start distance (window ±d R_E, the same inbound and outbound): 18 (the paper's), 12, 8, 6;
#   steps per contact duration (dt = t_c / samples): 15, 30 (default), 60, at ±8 R_E;
#   critical speed (paper §3.3): 0 (off), 1e-10 m/s (default), 1e-8 m/s, at ±8 R_E.
# Each run is compared with the finest of its axis over the common window (±6 R_E) by
#   build/bin/tidepile run workflows/study-local.yaml -j 2
#   /usr/bin/python3 scripts/study_local.py .tidepile/runs/study-local/outputs > table.md
# which gives the table and figure of docs/numerics.md ("Local simulation").
version: 1
description: Local-simulation study - start distance, time step and critical speed at p_y, trajectory 2
matrix:
  start_distance: [18, 12, 8, 6]
  samples: [15, 30, 60]
  critical_speed: [0, 1.0e-10, 1.0e-8]
stages:
  body: {run: rubblepile}
  flyby:
    run: flyby
    params: {trajectory: 2}
    inputs: {body: body}
  forcing:
    run: forcing
    params: {sites: "p_y", map_longitudes: 12, map_latitudes: 6}
    inputs: {flyby: flyby, body: body}
  pile:
    run: sandpile
    params: {material: glass_beads, free_grains: 200, floor_radius: 0.3, outlet_radius: 0.08, top_radius: 0.15,
             outlet_height: 0.1, cone_height: 0.1}
    threads: 1
  by_start:
    run: local
    params: {site: p_y, start_distance: "${start_distance}", end_distance: "${start_distance}", hold: 100}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  by_step:
    run: local
    params: {site: p_y, start_distance: 8, end_distance: 8, hold: 100, samples_per_contact: "${samples}"}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  by_critical_speed:
    run: local
    params: {site: p_y, start_distance: 8, end_distance: 8, hold: 100, critical_speed: "${critical_speed}"}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  # the same two axes at ±6 R_E after 800 s of re-equilibration (with 100 s the pile is still
  # relaxing from its build when the window opens, and the axes above measure that relaxation)
  by_step_held:
    run: local
    params: {site: p_y, start_distance: 6, end_distance: 6, hold: 800, samples_per_contact: "${samples}"}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  by_critical_speed_held:
    run: local
    params: {site: p_y, start_distance: 6, end_distance: 6, hold: 800, critical_speed: "${critical_speed}"}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche_by_step_held:
    run: avalanche
    inputs: {local: by_step_held}
  avalanche_by_critical_speed_held:
    run: avalanche
    inputs: {local: by_critical_speed_held}
  avalanche_by_start:
    run: avalanche
    inputs: {local: by_start}
  avalanche_by_step:
    run: avalanche
    inputs: {local: by_step}
  avalanche_by_critical_speed:
    run: avalanche
    inputs: {local: by_critical_speed}
