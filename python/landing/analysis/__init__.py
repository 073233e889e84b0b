"""What is made of many runs: the paper's studies, the benchmarks, the real-time runs, and their pages."""
