# The whole 2029 campaign (paper §3.3: "small-scale avalanches are widely distributed and manifest
# independently of the asteroid orientation and the sandpile location"): 3 materials x 3 poles x 12
# fiducial trajectories = 108 local runs, one pile per material as the paper ran them, each with its
# no-flyby reference (the forcing held at F_E(t_start) of its own trajectory) and its avalanche
# analysis. The graph merges identical instances: 1 body, 3 sandpiles, 12 flybys, 12 forcings (all
# three poles each), 108 local + 108 reference runs, 108 analyses; campaign.csv gets one row per
# matrix point, and `stats` reduces it to the event probabilities and the tests of independence.
#
# Each material runs at the fastest setting of issue 31 whose error was measured against the exact
# run of the same pile (docs/local.md; the local stage's defaults stay the exact run's):
# - all: a quiet start (damped at 0.1/s to 1e-16 J under the window start's forcing), the 1500 s
#   hold, quiescence at 1e-16 J with grain quiescence and the settle after a wake (20/s); each local
#   run starts from its reference's quiet start (bit-identical to damping its own), and the
#   reference, held at that start's forcing, sleeps through its window;
# - glass beads: grain level 1e-17 J and naps to 1e-3 of the effective gravity ("fastest": the same
#   displaced grains and classification on three piles, events up to 2.2 min late,
#   docs/results/quiescence-window-nap-wake.md);
# - gravel: grain level 1e-17 J ("fast": events within 0.3 min on the perigee windows, the same
#   grains within 0.016 r; the swing's start of seed 1 9 min late, docs/local.md "The grain level");
# - smooth: the share level (grain_kinetic_energy 0), at which a smooth run is the exact run where
#   the pile moves (a level of 1e-17 J changed seed 3's slide: docs/local.md "The grain level").
#
# Shards (issue 32: each well under 2 hours on the 2 cores; commit each campaign table under
# docs/results/apophis-2029-campaign/ as it completes, `scripts/campaign_shard.py`):
#   build/bin/tidepile run workflows/apophis-2029-campaign.yaml --only material=glass_beads \
#       --only trajectory=1,2,3,4 -j 2
#   build/bin/tidepile run workflows/apophis-2029-campaign.yaml --dry-run   (what would run)
version: 1
description: Apophis 2029 campaign - 3 materials x 3 poles x 12 trajectories, each material at its measured fast setting
matrix:
  material: [gravel, glass_beads, smooth]
  site: [p_x, p_y, p_z]
  trajectory: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
lookup:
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
    params: {material: "${material}", seed: 1}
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
