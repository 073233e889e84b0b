"""The wave-and-plant simulator: both vehicles, the sea, and the radio between them."""
