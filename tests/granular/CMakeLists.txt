# tests of libs/granular and tidepile-sandpile (issue 4)
