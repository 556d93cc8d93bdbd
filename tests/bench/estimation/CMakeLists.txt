# bench for the estimation core (issue 3)
