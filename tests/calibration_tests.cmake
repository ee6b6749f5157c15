# Suites of this area (twinbench_test(name source)).
