"""The bus: the channel table, the messages, the rule each channel's subscribers apply, the
simulator's end-of-run record, the wave map's message, and the reader of a run's log."""
