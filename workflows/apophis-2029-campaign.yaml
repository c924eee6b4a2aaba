# The whole 2029 campaign (paper §3.3: "results weakly dependent on site and orientation"):
# 3 materials x 3 poles x 12 fiducial trajectories = 108 local runs, each with its reference run
# (the forcing held at F_E(t_start) of its own trajectory, so the references differ too) and its
# avalanche analysis. The graph merges identical instances: 1 body, 3 sandpiles, 12 flybys,
# 12 forcings (all three poles each), 108 local + 108 reference runs, 108 analyses;
# campaign.csv gets one row per matrix point with the avalanche summary beside run times.
#   build/bin/tidepile run workflows/apophis-2029-campaign.yaml --dry-run   (what would run)
#   build/bin/tidepile run workflows/apophis-2029-campaign.yaml -j 2        (a workstation: days)
version: 1
description: Apophis 2029 campaign - 3 materials x 3 poles x 12 trajectories
matrix:
  material: [gravel, glass_beads, smooth]
  site: [p_x, p_y, p_z]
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
  pile:
    run: sandpile
    params: {material: "${material}", seed: 1}
    threads: 1
  local:
    run: local
    params: {site: "${site}"}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  reference:
    run: local
    params: {site: "${site}", no_flyby: true}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, reference: reference, sandpile: pile}
