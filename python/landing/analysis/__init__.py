"""What is made of runs: plots, the paper's studies, the benchmark."""
