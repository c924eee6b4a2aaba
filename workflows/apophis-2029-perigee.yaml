# Apophis 2029 near perigee: apophis-2029.yaml with the window cut to 6 R_E inbound and outbound
# (±27 min about perigee, where the forcing peaks: SPEC §5, "maximum changes within minutes of
# perigee"), so the three materials and their reference runs fit in about an hour on 2 cores.
# What the shorter window leaves out is measured in docs/numerics.md (start-distance study).
#   build/bin/tidepile run workflows/apophis-2029-perigee.yaml -j 2
version: 1
description: Apophis 2029 near perigee - three materials at p_y of trajectory 6, window 6 R_E to 6 R_E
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
    params: {site: p_y, start_distance: 6.0, end_distance: 6.0}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  reference:
    run: local
    params: {site: p_y, start_distance: 6.0, end_distance: 6.0, no_flyby: true}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, reference: reference, sandpile: pile}
  report:
    run: report
    params: {title: "Apophis 2029 near perigee at p_y of trajectory 6"}
    inputs: {forcing: forcing, sandpile: {gather: pile}, local: {gather: local}, reference: {gather: reference}, avalanche: {gather: avalanche}}
