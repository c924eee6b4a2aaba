# Work-precision of the forcing record (issue 11): the flyby's output cadence against the cubic
# interpolation error of F_E and of the slope angle that the local stage will see, and the run
# time. The table of docs/numerics.md comes from this run's campaign.csv:
#   build/bin/tidepile run workflows/study-forcing-cadence.yaml -j 2
version: 1
description: Forcing cadence study - trajectory 2 (the strongest), p_x, p_y, p_z
matrix:
  cadence: [2, 5, 10, 20, 50, 100, 200, 500]
stages:
  body: {run: rubblepile}
  flyby:
    run: flyby
    params: {trajectory: 2, cadence: "${cadence}"}
    inputs: {body: body}
  forcing:
    run: forcing
    params: {sites: "p_x,p_y,p_z", map_longitudes: 36, map_latitudes: 18}
    inputs: {flyby: flyby, body: body}
