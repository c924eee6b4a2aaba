# Error against cost of quiescence (issue 31): the three materials on three piles each (seeds 1-3),
# at p_y of trajectory 2 (the paper's strongest case, §3.3) over its perigee window (+-5.97 R_E, where the
# forcing changes fastest), each pile run exactly and with grain quiescence, both after the same
# quiet start. The exact run of a pile is the truth its quiescent run is measured against; the spread
# between the piles is what an error must stay within.
#   build/bin/tidepile run workflows/study-quiescence.yaml -j 2
#   /usr/bin/python3 scripts/study_quiescence.py .tidepile/runs/study-quiescence/outputs > table.md
# gives the table of docs/local.md ("Grain quiescence"). Shards: seed 1 (the store's piles of 06d6e84)
# was run by hand (docs/local.md gives its commands); seed 2 was a shard of its own (2026-12-24, code
# 1252f0b, the quiescent run without the settle: docs/results/study-quiescence-seed2.md); seed 3 is the
# shard in `seed:` below, its quiescent run with the settle after a wake (wake_damping 20/s,
# docs/results/study-quiescence-seed3.md).
version: 1
description: Quiescence study - three materials x three piles, exact and grain-quiescent runs near perigee
matrix:
  material: [gravel, glass_beads, smooth]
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
    params: {site: p_y, start_distance: 5.97, end_distance: 5.97, hold: 300, quiet_damping: 0.1}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  quiescent:
    run: local
    params: {site: p_y, start_distance: 5.97, end_distance: 5.97, hold: 300, quiet_damping: 0.1,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  # the paper's reference (§3.3: "Simulations of sandpiles without a flyby were carried out first"):
  # what the pile does on its own over the same time, so that a move is the planet's only if the
  # reference does not make it
  reference:
    run: local
    params: {site: p_y, start_distance: 5.97, end_distance: 5.97, hold: 300, quiet_damping: 0.1, no_flyby: true}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  events_exact:
    run: avalanche
    inputs: {local: exact, sandpile: pile}
  events_against_reference:
    run: avalanche
    inputs: {local: exact, reference: reference, sandpile: pile}
  events_quiescent:
    run: avalanche
    inputs: {local: quiescent, sandpile: pile}
