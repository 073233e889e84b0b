"""Cooperative multirotor-USV landing by sequential distributed MPC."""
