# The flexible rubble pile at 5.6 R_E (paper §3.1, Table 2, Fig. 6): delta sigma / sigma of the
# shape factor for six bulk densities x unimodal (2855 equal spheres, close packed) / bimodal
# (181 + 1569 random) x the three materials, with a reference run in isolation (no tide, the same
# window) for each point: its delta sigma / sigma is the floor under which a change is not resolved.
# The table of docs/reshape.md comes from this run's campaign.csv:
#   build/bin/tidepile run workflows/reshape-density.yaml -j 2
#   (columns reshape.delta_sigma_over_sigma, reference.delta_sigma_over_sigma, ... of .tidepile/runs/reshape-density/campaign.csv)
version: 1
description: Flexible rubble pile at 5.6 R_E - 6 densities x unimodal/bimodal x 3 materials
matrix:  # material and model outermost: each material's density sweep completes first (Fig. 6 grows by curves)
  material: [gravel, glass_beads, smooth]
  model: [lattice, bimodal]
  density: [2400, 2000, 1500, 1000, 500, 100]
# The bimodal piles come to rest more slowly (docs/reshape.md, Table 2: at 0.5 g/cm3 the glass-bead
# pile settles at 142 520 s); the criterion is the same for every pile (settle_rule: rest), the
# longest settling longer for them.
lookup:
  settle_max: {by: model, values: {lattice: 40000, bimodal: 200000}}
stages:
  body:
    run: rubblepile
    params: {model: "${model}"}
  reshape:
    run: reshape
    params: {material: "${material}", bulk_density: "${density}", perigee_distance: 5.6, settle_max: "${settle_max}"}
    inputs: {body: body}
    threads: 1
  reference:
    run: reshape
    params: {material: "${material}", bulk_density: "${density}", perigee_distance: 5.6, no_flyby: true,
             settle_max: "${settle_max}"}
    inputs: {body: body}
    threads: 1
