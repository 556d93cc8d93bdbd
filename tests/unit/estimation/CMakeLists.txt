# unit tests of the estimation core (issue 3)
