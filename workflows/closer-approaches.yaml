# Closer approaches (paper §3.4, Figs. 13-14): the same encounter speed of 8.4 km/s at perigee
# distances of 4.0 and 2.0 R_E, trajectory 1, pole p_x (the paper's choice), the three materials x
# K = 3 piles (seeds 1-3), each with its no-flyby reference, at the campaign's settings
# (workflows/apophis-2029-campaign.yaml: the quiet start, quiescence, each material's measured level).
# The paper: small but visible shape changes at 4.0 R_E, more grains than at 5.6 R_E and the gravel
# spike; massive avalanches at 2.0 R_E, the piles slumping toward the receding planet (SPEC §5).
# The window is 18 R_E in and out, as at 5.6 R_E: 4.4 h each way at 4.0 R_E, 7.0 h at 2.0 R_E.
#   build/bin/tidepile run workflows/closer-approaches.yaml --only perigee=4.0 --only material=glass_beads -j 2
version: 1
description: Closer approaches - 4.0 and 2.0 R_E, trajectory 1, p_x, three materials x 3 piles
matrix:
  material: [gravel, glass_beads, smooth]
  perigee: [4.0, 2.0]
  seed: [1, 2, 3]
lookup:
  grain_level: {by: material, values: {gravel: 1.0e-17, glass_beads: 1.0e-17, smooth: 0}}
  nap_wake: {by: material, values: {gravel: 0, glass_beads: 1.0e-3, smooth: 0}}
  # the 2.0 R_E piles collapse and spin on about the vertical, on their one contact with the ground, for
  # the hours after perigee; with keep_free_spins they nap (docs/local.md, "Free spins": gravel seed 3
  # 2.94x faster, its collapse's measures within the piles' spread)
  free_spins: {by: perigee, values: {4.0: false, 2.0: true}}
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
    params: {material: "${material}", seed: "${seed}"}
    threads: 1
  local:
    run: local
    params: {site: p_x, quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20,
             grain_kinetic_energy: "${grain_level}", nap_wake_change: "${nap_wake}", keep_free_spins: "${free_spins}"}
    inputs: {sandpile: pile, forcing: forcing, quiet_start: reference}
    threads: 1
  reference:
    run: local
    params: {site: p_x, no_flyby: true, quiet_damping: 0.1, quiet_kinetic_energy: 1.0e-16,
             quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true, wake_damping: 20,
             grain_kinetic_energy: "${grain_level}", nap_wake_change: "${nap_wake}", keep_free_spins: "${free_spins}"}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, reference: reference, sandpile: pile, forcing: forcing}
  report:
    run: report
    params: {title: "Closer approaches: trajectory 1, p_x"}
    inputs: {local: {gather: local}, reference: {gather: reference}, avalanche: {gather: avalanche}}
