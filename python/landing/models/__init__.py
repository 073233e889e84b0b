"""Vehicle models, each written once for the OCPs and the simulated plants."""
