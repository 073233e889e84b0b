"""Foxglove views of a run: the scene built from its messages (scene, stream), written to an MCAP
file (mcap_export, the `landing export` command) or served live (live, `landing run --foxglove`)."""
