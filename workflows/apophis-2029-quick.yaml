# The embedded default workflow (`tidepile run` with no argument): a quick end-to-end pass.
# It grows as the stages land; today it runs the stages that exist.
version: 1
description: Apophis 2029, quick look — soft-sphere parameters of the three materials
matrix:
  material: [gravel, glass_beads, smooth]
stages:
  contact:
    run: params
    params:
      material: ${material}
