# libs/granular: grain-size distribution, rough floor, funnel pour, settling, pile metrics (issue 4)
