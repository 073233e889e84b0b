"""A Gaussian-process map of f_W learned online from the USV's tilt observations."""
