# The embedded default workflow (`tidepile run` with no argument): a quick end-to-end pass over
# every stage of the method, a couple of minutes on 2 cores: the body model, the strongest
# fiducial flyby (trajectory 6), the forcing at the poles, a small 200-grain glass-bead pile,
# its local run through ±15 min of perigee at p_y (after 800 s of re-equilibration under the
# forcing: a shorter hold leaves the pile relaxing into the window) with the avalanche analysis, the contact
# constants of the three materials, and the report. The full-size runs are apophis-2029.yaml
# (18 R_E to 18 R_E) and apophis-2029-perigee.yaml (6 R_E). The small pile's funnel and disk suit
# all three materials: change `material` alone (test SmallScene: every grain stands on the disk;
# a 0.08 m outlet stalls gravel, a 0.3 m disk loses smooth grains over its edge).
version: 1
description: Apophis 2029, quick look - body, the strongest fiducial flyby, forcing at the poles, a small pile through perigee, avalanche analysis, report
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
    params: {sites: "p_x,p_y,p_z", map_longitudes: 36, map_latitudes: 18}
    inputs: {flyby: flyby, body: body}
  contact:
    run: params
    params: {material: "${material}"}
  pile:
    run: sandpile
    params: {material: glass_beads, free_grains: 200, floor_radius: 0.4, outlet_radius: 0.1, top_radius: 0.15,
             outlet_height: 0.1, cone_height: 0.1}
    threads: 1
  local:
    run: local
    params: {site: p_y, start_distance: 5.7, end_distance: 5.7, hold: 800}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, sandpile: pile}
  report:
    run: report
    params: {title: "Apophis 2029 quick look"}
    inputs: {body: body, flyby: flyby, forcing: forcing, sandpile: pile, local: local, avalanche: avalanche}
