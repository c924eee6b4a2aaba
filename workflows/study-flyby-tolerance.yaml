# Work-precision of the flyby (issue 11): the DOP853 tolerance against the orbit error (against
# the analytic hyperbola), the drift of the invariants and the stage's run time; trajectory 1 at
# 5.6 R_E, the 2855-sphere body. Table in docs/flyby.md, figure in docs/numerics.md:
#   build/bin/tidepile run workflows/study-flyby-tolerance.yaml
#   build/bin/tidepile-report --in 'campaign[flyby-tolerance]=.tidepile/runs/study-flyby-tolerance/campaign.h5' --out wp/report.h5
version: 1
description: Flyby tolerance study - DOP853 rtol against orbit error, invariants and run time
matrix:
  tolerance: [1.0e-6, 1.0e-8, 1.0e-10, 1.0e-11, 1.0e-12, 1.0e-13]
stages:
  body: {run: rubblepile}
  flyby:
    run: flyby
    params: {trajectory: 1, tolerance: "${tolerance}"}
    inputs: {body: body}
