# The embedded default workflow (`tidepile run` with no argument): a quick end-to-end pass over
# the stages that exist, a few seconds on 2 cores. It grows with the pipeline: the sandpile and
# local simulation stages join it when they land.
version: 1
description: Apophis 2029, quick look - body model, the strongest fiducial flyby, the forcing at the poles, and the contact constants of the three materials
matrix:
  material: [gravel, glass_beads, smooth]
stages:
  body:
    run: rubblepile
  flyby:
    run: flyby
    params: {trajectory: 2}
    inputs: {body: body}
  forcing:
    run: forcing
    params: {sites: "p_x,p_y,p_z", map_longitudes: 36, map_latitudes: 18}
    inputs: {flyby: flyby, body: body}
  contact:
    run: params
    params: {material: "${material}"}
  report:
    run: report
    params: {title: "Apophis 2029 quick look"}
    inputs: {body: body, forcing: forcing}
