# CI regression: the default twin, 8 campaign poses with fk-ICP and FPFH, run under ctest with
# --verify (tests/tools/cli_test.cpp). Tolerances from the measured campaign (README).
# Everything else as scenarios/default.yaml; keys, units and defaults: scenarios/README.md.
extends: default.yaml

verification:
  poses: 8
  methods: [fk-icp, fpfh]
  tolerance_mm: 1.0
  tolerance_deg: 0.35
  min_success_percent: 87.5
  model_from: default.yaml
  bound_estimator: max       # 8 poses are too few for the 46-parameter error model
