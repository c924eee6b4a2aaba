# Pile ensembles (issue 32): K = 5 piles per material, the default 1683-grain pile of each SPEC
# material poured with seeds 1-5 (the seed draws the radii and the release-site jitter), so that a
# site's answer can be given with the pile-to-pile spread. Each pile records its theta_S, height,
# solid fraction and coordination (/summary); the spread per material (mean +- sd) of
# docs/sandpile.md comes from
#   build/bin/tidepile run workflows/sandpile-ensemble.yaml -j 2      (~15 builds of 1.5-4 min on one core)
#   /usr/bin/python3 scripts/sandpile_ensemble.py workflows/.tidepile/runs/sandpile-ensemble/outputs/pile/*.h5
version: 1
description: Pile ensembles - five 1683-grain piles (seeds 1-5) of each material
matrix:
  material: [gravel, glass_beads, smooth]
  seed: [1, 2, 3, 4, 5]
stages:
  pile:
    run: sandpile
    params: {material: "${material}", seed: "${seed}"}
    threads: 1
