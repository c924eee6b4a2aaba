# Closer approaches (paper §3.4, Figs. 13-14): the same encounter speed of 8.4 km/s at perigee
# distances of 4.0 and 2.0 R_E, trajectory 1, pole p_x, the three default sandpiles. The paper:
# small but visible shape changes at 4.0 R_E, massive avalanches at 2.0 R_E (SPEC §5).
#   build/bin/tidepile run workflows/closer-approaches.yaml -j 2
version: 1
description: Closer approaches - 4.0 and 2.0 R_E, trajectory 1, p_x, three materials
matrix:
  material: [gravel, glass_beads, smooth]
  perigee: [4.0, 2.0]
stages:
  body:
    run: rubblepile
  flyby:
    run: flyby
    params: {trajectory: 1, perigee_distance: "${perigee}", perigee_speed: 8400.0}
    inputs: {body: body}
  forcing:
    run: forcing
    params: {sites: "p_x"}
    inputs: {flyby: flyby, body: body}
  pile:
    run: sandpile
    params: {material: "${material}", seed: 1}
    threads: 1
  local:
    run: local
    params: {site: p_x}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  reference:
    run: local
    params: {site: p_x, no_flyby: true}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, reference: reference, sandpile: pile}
  report:
    run: report
    params: {title: "Closer approaches: trajectory 1, p_x"}
    inputs: {local: {gather: local}, reference: {gather: reference}, avalanche: {gather: avalanche}}
