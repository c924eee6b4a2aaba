# Why Table 2's unimodal values rise as the density falls (docs/reshape.md): the reshape stage
# scales k_n with the pile's own gravity (overlap_target fixed, so k_n ∝ ρ²). These runs keep
# k_n at its 2.4 g/cm³ value instead, overlap_target = 0.005 (ρ / 2400)², unimodal gravel at 5.6 R_E
# at 1.0 and 0.5 g/cm³, and the three materials at 0.1 g/cm³ (inside the fluid Roche limit);
# compare their delta_sigma_over_sigma with the same points of reshape-density.yaml; the two
# no-flyby references give the floor under which a change is not resolved.
#   build/bin/tidepile run workflows/reshape-fixed-stiffness.yaml -j 2
# (the six 0.1 g/cm³ runs: an estimated ~1 CPU-hour, fixed k_n on a 24x lighter pile giving a 4.9x shorter dt)
version: 1
description: Unimodal piles at 1.0, 0.5 (gravel) and 0.1 g/cm3 (the three materials) with the contact stiffness of 2.4 g/cm3
stages:
  body:
    run: rubblepile
    params: {model: lattice}
  reshape_1000:
    run: reshape
    params: {material: gravel, bulk_density: 1000, overlap_target: 8.68e-4, perigee_distance: 5.6}
    inputs: {body: body}
    threads: 1
  reshape_500:
    run: reshape
    params: {material: gravel, bulk_density: 500, overlap_target: 2.17e-4, perigee_distance: 5.6}
    inputs: {body: body}
    threads: 1
  reference_1000:
    run: reshape
    params: {material: gravel, bulk_density: 1000, overlap_target: 8.68e-4, perigee_distance: 5.6, no_flyby: true}
    inputs: {body: body}
    threads: 1
  reference_500:
    run: reshape
    params: {material: gravel, bulk_density: 500, overlap_target: 2.17e-4, perigee_distance: 5.6, no_flyby: true}
    inputs: {body: body}
    threads: 1
  reshape_100_gravel:
    run: reshape
    params: {material: gravel, bulk_density: 100, overlap_target: 8.68e-6, perigee_distance: 5.6}
    inputs: {body: body}
    threads: 1
  reference_100_gravel:
    run: reshape
    params: {material: gravel, bulk_density: 100, overlap_target: 8.68e-6, perigee_distance: 5.6, no_flyby: true}
    inputs: {body: body}
    threads: 1
  reshape_100_glass_beads:
    run: reshape
    params: {material: glass_beads, bulk_density: 100, overlap_target: 8.68e-6, perigee_distance: 5.6}
    inputs: {body: body}
    threads: 1
  reference_100_glass_beads:
    run: reshape
    params: {material: glass_beads, bulk_density: 100, overlap_target: 8.68e-6, perigee_distance: 5.6, no_flyby: true}
    inputs: {body: body}
    threads: 1
  reshape_100_smooth:
    run: reshape
    params: {material: smooth, bulk_density: 100, overlap_target: 8.68e-6, perigee_distance: 5.6}
    inputs: {body: body}
    threads: 1
  reference_100_smooth:
    run: reshape
    params: {material: smooth, bulk_density: 100, overlap_target: 8.68e-6, perigee_distance: 5.6, no_flyby: true}
    inputs: {body: body}
    threads: 1
