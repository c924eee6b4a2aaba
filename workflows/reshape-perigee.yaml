# The flexible rubble pile at closer approaches (paper §3.5, Table 3): 2.4 g/cm^3, perigee 4.0 and
# 2.0 R_E at 8.4 km/s, unimodal / bimodal x the three materials (start and end at 18 R_E as the flyby).
# The fluid Roche limit at 2.4 g/cm^3 is 3.22 R_E: 4.0 R_E is outside it, 2.0 R_E inside.
#   build/bin/tidepile run workflows/reshape-perigee.yaml -j 2
#   (columns reshape.delta_sigma_over_sigma, ... of .tidepile/runs/reshape-perigee/campaign.csv)
version: 1
description: Flexible rubble pile at 4.0 and 2.0 R_E - 2.4 g/cm^3, unimodal/bimodal x 3 materials
matrix:
  perigee: [4.0, 2.0]
  model: [lattice, bimodal]
  material: [gravel, glass_beads, smooth]
stages:
  body:
    run: rubblepile
    params: {model: "${model}"}
  reshape:
    run: reshape
    params: {material: "${material}", bulk_density: 2400, perigee_distance: "${perigee}"}
    inputs: {body: body}
    threads: 1
