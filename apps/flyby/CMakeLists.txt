# tidepile-flyby (issue 5)
