# The flexible rubble pile through closer approaches (paper §3.1, Table 3): 2.4 g/cm^3, unimodal /
# bimodal x the three materials at 4.0 R_E and at 2.0 R_E (inside the 3.22 R_E fluid Roche limit).
# At 2.0 R_E the tide pulls the pile apart and throws boulders back together faster than the
# contacts chosen for its static load (overlap_target 0.005) hold within the 5 % overlap limit
# (the guard stops such runs, "an impact faster than k_n holds"); those runs use contacts 2.5x
# stiffer (overlap_target 0.002: impact overlaps 1/1.6, dt 1/1.6). Each point has its reference without
# the planet over the same window (reference_4, reference_2). The table of docs/reshape.md:
#   build/bin/tidepile run workflows/reshape-perigee.yaml -j 2
#   /usr/bin/python3 scripts/reshape_tables.py .tidepile/runs/reshape-density/campaign.h5 \
#       .tidepile/runs/reshape-perigee/campaign.h5
version: 1
description: Flexible rubble pile at 4.0 and 2.0 R_E - 2.4 g/cm^3, unimodal/bimodal x 3 materials
matrix:
  model: [lattice, bimodal]
  material: [gravel, glass_beads, smooth]
stages:
  body:
    run: rubblepile
    params: {model: "${model}"}
  reshape_4:
    run: reshape
    params: {material: "${material}", bulk_density: 2400, perigee_distance: 4.0}
    inputs: {body: body}
    threads: 1
  reshape_2:
    run: reshape
    params: {material: "${material}", bulk_density: 2400, perigee_distance: 2.0, overlap_target: 0.002}
    inputs: {body: body}
    threads: 1
  # the same piles without the planet over each window: their creep, the floor under which a change
  # is not the tide's (issue 38)
  reference_4:
    run: reshape
    params: {material: "${material}", bulk_density: 2400, perigee_distance: 4.0, no_flyby: true}
    inputs: {body: body}
    threads: 1
  reference_2:
    run: reshape
    params: {material: "${material}", bulk_density: 2400, perigee_distance: 2.0, overlap_target: 0.002, no_flyby: true}
    inputs: {body: body}
    threads: 1
