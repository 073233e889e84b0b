"""Campaigns: many seeded runs over a grid of scenario overrides, executed on Dask, tabulated."""
