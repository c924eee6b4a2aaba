# Issue 7's benchmark (docs/BENCHMARKS.md, "Local stage"): one full default 2029 run of the local
# stage on 2 threads - the default glass-bead pile at p_y of trajectory 2, 18 R_E inbound to
# 18 R_E outbound after the 300 s hold (27.93 M steps of 1683 free grains on 2307 floor spheres).
# Its inputs are those of apophis-2029.yaml (the same store keys: built once for both).
#   build/bin/tidepile run workflows/benchmark-local-full.yaml -j 2 --threads 2
#   build/bin/tidepile show local workflows/benchmark-local-full.yaml   # its run time; steps/s = 2.793e7 / it
# Nothing else should run meanwhile (a busy core halves a 2-thread run). Interrupted, it continues
# from its checkpoint, and its run time counts every segment.
version: 1
description: benchmark - one full default local run (glass beads, p_y of trajectory 2, 18 to 18 R_E) on 2 threads
stages:
  body:
    run: rubblepile
  flyby:
    run: flyby
    params: {trajectory: 2}
    inputs: {body: body}
  forcing:
    run: forcing
    params: {sites: "p_x,p_y,p_z"}
    inputs: {flyby: flyby, body: body}
  pile:
    run: sandpile
    params: {material: glass_beads, seed: 1}
    threads: 1
  local:
    run: local
    params: {site: p_y, hold: 300}  # the hold of the recorded benchmark rows (the stage's default is 1500 s)
    inputs: {sandpile: pile, forcing: forcing}
    threads: 2
