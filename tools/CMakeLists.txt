# The twinbench command line and the benchmark programs.
