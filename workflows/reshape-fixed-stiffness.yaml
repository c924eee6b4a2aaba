# Why Table 2's unimodal values rise as the density falls (docs/reshape.md): the reshape stage
# scales k_n with the pile's own gravity (overlap_target fixed, so k_n ∝ ρ²). These two runs keep
# k_n at its 2.4 g/cm³ value instead, overlap_target = 0.005 (ρ / 2400)², unimodal gravel at 5.6 R_E;
# compare their delta_sigma_over_sigma with the same points of reshape-density.yaml; the two
# no-flyby references give the floor under which a change is not resolved.
#   build/bin/tidepile run workflows/reshape-fixed-stiffness.yaml -j 2
version: 1
description: Unimodal gravel at 1.0 and 0.5 g/cm3 with the contact stiffness of 2.4 g/cm3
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
