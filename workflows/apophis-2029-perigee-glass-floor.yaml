# The glass-bead pile near perigee on its two possible floors: the default rough floor of gravel
# spheres (floor_material: ground, the floor every default pile stands on) and a floor of glass-bead
# spheres (floor_material: pile, the paper's Fig. 1 caption: "the same constituent spheres ... for
# the free particles and the rigid particles"). On gravel the pile stays put; on its own material
# it has the paper's few small slides near perigee (docs/local.md). Same window, site and forcing as
# apophis-2029-perigee.yaml, whose cached stages (body, flyby, forcing, the gravel-floor pile and
# its runs) this workflow reuses.
#   build/bin/tidepile run workflows/apophis-2029-perigee-glass-floor.yaml -j 2
version: 1
description: Apophis 2029 near perigee - the glass-bead pile on a gravel floor and on a glass-bead floor, p_y of trajectory 2
matrix:
  floor: [ground, pile]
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
    params: {material: glass_beads, floor_material: "${floor}", seed: 1}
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
    params: {title: "The glass-bead pile near perigee on a gravel floor and on a glass-bead floor"}
    inputs: {forcing: forcing, sandpile: {gather: pile}, local: {gather: local}, reference: {gather: reference}, avalanche: {gather: avalanche}}
