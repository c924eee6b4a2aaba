# The whole window (18 R_E -> 18 R_E, issue 31): the fast setting of gravel and glass-bead piles
# against the exact run of the same pile, three piles per material, at p_y of trajectory 2 (the
# paper's strongest case, §3.3). Both runs start from the same quiet start, damped at 0.1/s until
# the pile's kinetic energy stayed at most 1e-16 J for a second (the level quiescence sleeps at, so
# that the fast run's hold sleeps from its first look), then hold 1500 s under the window start's
# forcing. The fast setting: quiescence at 1e-16 J, grain quiescence with a grain level of 1e-17 J,
# and the settle after a wake at 20/s (docs/local.md, "The grain level"). Smooth piles are left
# out: their run at the share level is the exact run within 10 % of its cost (docs/local.md).
#   build/bin/tidepile run workflows/study-quiescence-window.yaml -j 2
#   /usr/bin/python3 scripts/study_quiescence.py workflows/.tidepile/runs/study-quiescence-window/outputs fast
# gives the table of docs/results/quiescence-window-seed<N>.md. Shards: one seed each (`seed:`
# below), each about 70 min on the 2 cores (two exact runs of ~1 h on one thread each, beside each other).
version: 1
description: The whole window - fast setting against the exact run, gravel and glass beads, piles by seed
matrix:
  material: [gravel, glass_beads]
  seed: [3]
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
    params: {site: p_y, hold: 1500, quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16}
    # the fast run's quiet start, to the bit the one this run would damp itself (the shards of
    # 2026-12-24 each damped their own: the same start, docs/local.md)
    inputs: {sandpile: pile, forcing: forcing, quiet_start: fast}
    threads: 1
  fast:
    run: local
    params: {site: p_y, hold: 1500, quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20,
             grain_kinetic_energy: 1.0e-17}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  fastest:
    run: local
    # the fast setting whose naps of the whole pile end when the effective gravity moved by 1e-3 of
    # itself instead of 1e-4 (nap_wake_change; a moving set's frozen grains still thaw at 1e-4)
    params: {site: p_y, hold: 1500, quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20,
             grain_kinetic_energy: 1.0e-17, nap_wake_change: 1.0e-3}
    inputs: {sandpile: pile, forcing: forcing, quiet_start: fast}
    threads: 1
  events_exact:
    run: avalanche
    params: {energy_floor: 1.0e-12}
    inputs: {local: exact, sandpile: pile}
  events_fast:
    run: avalanche
    params: {energy_floor: 1.0e-12}
    inputs: {local: fast, sandpile: pile}
  events_fastest:
    run: avalanche
    params: {energy_floor: 1.0e-12}
    inputs: {local: fastest, sandpile: pile}
