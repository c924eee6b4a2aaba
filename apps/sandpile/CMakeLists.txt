# tidepile-sandpile (issue 4)
