# Pile ensembles at the strongest and the weakest site of the fiducial table (issue 32): whether a
# pile slides depends on the pile (docs/local.md), so each material runs K = 5 piles (seeds 1-5,
# the piles of workflows/sandpile-ensemble.yaml) at
# - the strongest: p_y of trajectory 6, the largest slope change at a pole (1.065 deg;
#   docs/fiducial-trajectories.md; the paper's strongest case, p_y of trajectory 2, is 1.049 deg here),
# - the weakest: p_z of trajectory 1, where the slope does not change at all (0.0000 deg: the planet
#   stays in the spin's equator plane, so the tide at the spin pole lies along its normal) and only
#   the effective gravity's size does,
# each with its no-flyby reference, at the campaign's settings (workflows/apophis-2029-campaign.yaml,
# whose seed-1 runs these are: the same cache keys). The spread over seeds at one site is the pile
# effect; the campaign's spread over sites with one pile is the site effect.
#   build/bin/tidepile run workflows/apophis-2029-ensembles.yaml --only material=glass_beads -j 2
version: 1
description: Apophis 2029 pile ensembles - 3 materials x 5 piles at the strongest and the weakest pole
matrix:
  material: [gravel, glass_beads, smooth]
  case: [strongest, weakest]
  seed: [1, 2, 3, 4, 5]
lookup:
  site: {by: case, values: {strongest: p_y, weakest: p_z}}
  trajectory: {by: case, values: {strongest: 6, weakest: 1}}
  grain_level: {by: material, values: {gravel: 1.0e-17, glass_beads: 1.0e-17, smooth: 0}}
  nap_wake: {by: material, values: {gravel: 0, glass_beads: 1.0e-3, smooth: 0}}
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
    params: {material: "${material}", seed: "${seed}"}
    threads: 1
  local:
    run: local
    params: {site: "${site}", quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20,
             grain_kinetic_energy: "${grain_level}", nap_wake_change: "${nap_wake}"}
    inputs: {sandpile: pile, forcing: forcing, quiet_start: reference}
    threads: 1
  reference:
    run: local
    params: {site: "${site}", no_flyby: true, quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20,
             grain_kinetic_energy: "${grain_level}", nap_wake_change: "${nap_wake}"}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, reference: reference, sandpile: pile, forcing: forcing}
