# Apophis 2029 at full size (paper §3.3, Fig. 12): the three default 1683-grain sandpiles
# at pole p_y of the strongest fiducial trajectory (6, docs/fiducial-trajectories.md), driven
# from 18 R_E inbound to 18 R_E outbound, each with its reference run (forcing held at its
# start value for the same duration) and the avalanche analysis of both.
#   build/bin/tidepile run workflows/apophis-2029.yaml -j 2
# Cost: six local runs of ~2.7e7 steps of 1683 free grains (docs/BENCHMARKS.md: hours each on
# this 2-core machine); every stage is cached and a killed local run resumes from its checkpoint.
version: 1
description: Apophis 2029 - three materials at p_y of trajectory 6, full size, with reference runs and avalanche analysis
matrix:
  material: [gravel, glass_beads, smooth]
stages:
  body:
    run: rubblepile
  flyby:
    run: flyby
    params: {trajectory: 6}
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
    params: {site: p_y}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  reference:
    run: local
    params: {site: p_y, no_flyby: true}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, reference: reference, sandpile: pile}
  report:
    run: report
    params: {title: "Apophis 2029 at p_y of trajectory 6"}
    inputs: {body: body, forcing: forcing, sandpile: {gather: pile}, local: {gather: local}, reference: {gather: reference},
             avalanche: {gather: avalanche}}
