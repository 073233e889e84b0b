"""A run: the launcher that starts and supervises the processes, the controllers' settings files,
the summary of the run's log and its figures."""
