# The outer window on the quiet start (issue 31, lever 3): the exact run of a pile started closer
# to the planet (start_distance = end_distance = 12, 8 and 6 R_E, perigee 5.6 R_E) against the
# exact run of the same pile over the default 18 R_E window (workflows/study-quiescence-window.yaml),
# every run after the same quiet start (damped at 0.1/s to 1e-16 J under the forcing of its own
# window start) and hold (1500 s), at p_y of trajectory 2. Which start distance leaves the events
# near perigee, the displaced grains and the classification as the 18 R_E run has them is the
# answer per material (docs/local.md, "The outer window").
#   build/bin/tidepile run workflows/study-outer-window.yaml -j 2
#   scripts/compare_local_runs.py <18 R_E exact> <this run> <their avalanche files>
# Shards: one seed each (`seed:`), about 25 min on the 2 cores.
version: 1
description: The outer window - exact runs started at 12, 8 and 6 R_E against the 18 R_E run, gravel and glass beads
matrix:
  material: [gravel, glass_beads]
  seed: [3]
  start: [12, 8, 6]
stages:
  body: {run: rubblepile}
  flyby:
    run: flyby
    params: {trajectory: 2}
    inputs: {body: body}
  forcing:
    run: forcing
    params: {sites: "p_y"}
    inputs: {flyby: flyby, body: body}
  pile:
    run: sandpile
    params: {material: "${material}", seed: "${seed}"}
    threads: 1
  exact:
    run: local
    params: {site: p_y, start_distance: "${start}", end_distance: "${start}", hold: 1500, quiet_damping: 0.1,
             quiet_kinetic_energy: 1.0e-16}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  events:
    run: avalanche
    params: {energy_floor: 1.0e-12}
    inputs: {local: exact, sandpile: pile}
