# The three default sandpiles of the paper (§2.1, Fig. 1): N = 1683 grains of gravel, glass beads and
# smooth spheres on the rough floor, poured through the default funnel and settled under 1e-4 m/s^2.
# The table and images of docs/sandpile.md come from this run:
#   build/bin/tidepile run workflows/sandpiles.yaml -j 3   (or -j 2)
#   /usr/bin/python3 scripts/sandpile_side_view.py .tidepile/runs/sandpiles/outputs/pile/material=gravel.h5 docs/img/sandpile-gravel.png
version: 1
description: The three default 1683-grain sandpiles (gravel, glass beads, smooth)
matrix:
  material: [gravel, glass_beads, smooth]
stages:
  pile:
    run: sandpile
    params: {material: "${material}", seed: 1}
    threads: 1
