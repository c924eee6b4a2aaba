# Apophis 2029 at full size, the faster setting (issue 31): workflows/apophis-2029.yaml's stages with
# the local runs after a quiet start (0.1/s) and with quiescence (1e-16 J), grain quiescence and the
# settle after a wake (20/s). The defaults of the local stage stay the exact run's; this preset trades
# a stated error for time:
# - cost: the gravel pile's whole window (18 -> 18 R_E) took 544 s alone on 2 cores against 1661 s for
#   the exact run (docs/BENCHMARKS.md, "Local stage: the settle after a wake"); a smooth pile is never
#   quiet at 1e-16 J near perigee and costs what the exact run costs;
# - error, measured at p_y of trajectory 2 against the exact run of the same quiet start
#   (docs/local.md, "The settle after a wake"): gravel's post-perigee swing starts 0.8 min late and its
#   131 events fall within 1.5 min (median 0.0), the same displaced grain within 0.005 r, the same
#   classification; on the perigee window glass beads' events within 0.2 min, gravel's within 0.3 min.
#   Third-pile checks: workflows/study-quiescence.yaml.
# - faster for gravel and glass beads: add grain_kinetic_energy: 1.0e-17 to the local and reference
#   params (the gravel window in 208 s alone on 2 cores, the swing's start 0.2 min early, 131 events
#   within 0.3 min; perigee windows of both on two piles each at the exact run's answer); not for
#   smooth piles, whose slide it changes (seed 3: 64 grains for 73): docs/local.md, "The grain level".
#   With quiet_kinetic_energy: 1.0e-16 as well the hold sleeps from its first look: gravel seed 1 in
#   162 s, gravel and glass beads seed 3 in 264 s and 227 s alone on 2 cores, against exact runs of that
#   start: gravel's one event 0.2 min late, glass beads' up to 1.2 min late and a displaced grain 0.064 r
#   off (docs/results/quiescence-window-seed3.md); on the seed-1 and seed-2 piles 185-268 s alone, glass
#   beads seed 1 within every measure, gravel seed 1's first slip 9 min late (the same displaced grain and
#   classification; docs/results/quiescence-window-seed1-2.md). A deeper quiet start is another starting state: its
#   answer is to be compared with the exact run of the same start, not with this preset's.
# - fastest for glass beads: nap_wake_change: 1.0e-3 as well (naps of the whole pile end at 1e-3 of the
#   effective gravity; a moving set still thaws at 1e-4): the whole site encounter of the three glass-bead
#   piles in 61-112 s alone on 2 cores, the same displaced grains and classification, events up to
#   2.2 min late and a grain 0.078 r off on seed 3 (docs/results/quiescence-window-nap-wake.md);
#   not for gravel, which it slows (seed 2: 324 s against 264 s).
# - each flyby run starts from its reference's quiet start (--in quiet_start, bit-identical to damping
#   its own): a site's pair costs one quiet start; the reference then sleeps through its window.
#   build/bin/tidepile run workflows/apophis-2029-quiescent.yaml -j 2
version: 1
description: Apophis 2029 - three materials at p_y of trajectory 6, full size, quiet start and quiescence (the faster setting, error in docs/local.md)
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
    params: {site: p_y, quiet_damping: 0.1, quiescence_kinetic_energy: 1.0e-16, grain_quiescence: true,
             wake_damping: 20}
    # the reference's quiet start is this run's (the same pile, forcing and start; docs/local.md)
    inputs: {sandpile: pile, forcing: forcing, quiet_start: reference}
    threads: 1
  reference:
    run: local
    params: {site: p_y, no_flyby: true, quiet_damping: 0.1, quiescence_kinetic_energy: 1.0e-16,
             grain_quiescence: true, wake_damping: 20}
    inputs: {sandpile: pile, forcing: forcing}
    threads: 1
  avalanche:
    run: avalanche
    inputs: {local: local, reference: reference, sandpile: pile}
  report:
    run: report
    params: {title: "Apophis 2029 at p_y of trajectory 6, quiet start and quiescence"}
    inputs: {body: body, forcing: forcing, sandpile: {gather: pile}, local: {gather: local}, reference: {gather: reference},
             avalanche: {gather: avalanche}}
