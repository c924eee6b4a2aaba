# The whole window for smooth piles (issue 31): does a smooth pile sleep far from perigee? Smooth
# piles are never quiet near perigee at 1e-16 J (docs/local.md, "The grain level"), so their
# perigee-window run with quiescence is the exact run; this measures the full window, where the
# forcing changes slowly for hours. The fast setting at the share level (grain_kinetic_energy 0, the
# level that left the smooth perigee windows at the exact answer) against the exact run of the same
# quiet start, p_y of trajectory 2.
#   build/bin/tidepile run workflows/study-quiescence-smooth.yaml -j 2
#   /usr/bin/python3 scripts/study_quiescence.py workflows/.tidepile/runs/study-quiescence-smooth/outputs fast
version: 1
description: The whole window - smooth piles, fast setting at the share level against the exact run
matrix:
  material: [smooth]
  seed: [1]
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
    # its own quiet start: to the bit the fast run's (docs/local.md), damped again here because the
    # fast run of 2026-12-25 was written by a binary of another version label, which a quiet start's
    # fingerprint then named (since fixed: the code identity)
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  fast:
    run: local
    params: {site: p_y, hold: 1500, quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  events_exact:
    run: avalanche
    params: {energy_floor: 1.0e-12}
    inputs: {local: exact, sandpile: pile}
  events_fast:
    run: avalanche
    params: {energy_floor: 1.0e-12}
    inputs: {local: fast, sandpile: pile}
