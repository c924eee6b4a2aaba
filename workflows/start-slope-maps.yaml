# How level is the ground? The slope angle at the start of the record, theta_0, over the whole
# surface for three models of the asteroid's own gravity F_A (issue 28; docs/forcing.md):
#   - the sphere sum of the old default lattice (hcp, offset searched for the count: poles tilted),
#   - the sphere sum of the default lattice (fcc placed symmetrically: level poles),
#   - the homogeneous ellipsoid as a body model (exact field: the reference the paper's
#     "tri-axial ellipsoid model" stands for, paper §3.2).
# Same encounter for all (trajectory 6, the strongest at p_y). About 30 s on 2 cores:
#   build/bin/tidepile run workflows/start-slope-maps.yaml -j 2
#   /usr/bin/python3 scripts/report/start_slope_maps.py .tidepile/runs/start-slope-maps/outputs docs/img
version: 1
description: Start slope over the surface for three models of the asteroid's gravity (old lattice, symmetric lattice, ellipsoid)
stages:
  body_searched_hcp:
    run: rubblepile
    params: {lattice: hcp, placement: searched}
  body_symmetric_fcc:
    run: rubblepile
  body_ellipsoid:
    run: rubblepile
    params: {model: ellipsoid}
  flyby_searched_hcp:
    run: flyby
    params: {trajectory: 6}
    inputs: {body: body_searched_hcp}
  flyby_symmetric_fcc:
    run: flyby
    params: {trajectory: 6}
    inputs: {body: body_symmetric_fcc}
  flyby_ellipsoid:
    run: flyby
    params: {trajectory: 6}
    inputs: {body: body_ellipsoid}
  forcing_searched_hcp:
    run: forcing
    params: {sites: "p_x,p_y,p_z"}
    inputs: {flyby: flyby_searched_hcp, body: body_searched_hcp}
  forcing_symmetric_fcc:
    run: forcing
    params: {sites: "p_x,p_y,p_z"}
    inputs: {flyby: flyby_symmetric_fcc, body: body_symmetric_fcc}
  forcing_ellipsoid:
    run: forcing
    params: {sites: "p_x,p_y,p_z"}
    inputs: {flyby: flyby_ellipsoid, body: body_ellipsoid}
