# tests of libs/body and the rubblepile/flyby stages (issue 5)
