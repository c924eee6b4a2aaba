# The 12 fiducial flybys of Apophis at 5.6 R_E (paper §3.2, Fig. 8) and the forcing they cause:
# the largest slope change over the surface and at the poles (paper Figs. 9-11).
# The table of docs/fiducial-trajectories.md comes from this run's campaign.csv:
#   build/bin/tidepile run workflows/fiducial-trajectories.yaml -j 2
#   python3 scripts/fiducial_table.py .tidepile/runs/fiducial-trajectories/campaign.csv
version: 1
description: Apophis 2029 - the 12 fiducial trajectories and their slope changes
matrix:
  trajectory: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
stages:
  body:
    run: rubblepile
  flyby:
    run: flyby
    params: {trajectory: "${trajectory}"}
    inputs: {body: body}
  forcing:
    run: forcing
    params: {sites: "p_x,p_y,p_z"}
    inputs: {flyby: flyby, body: body}
