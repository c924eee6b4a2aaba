# tidepile-rubblepile (issue 5)
