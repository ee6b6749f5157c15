# A study of stiffness recovery (issue 18): twins of recover_stiffness.yaml, each with its
# own seed and its own true stiffness, drawn 20 % either side of the nominal per joint. Per
# twin: the campaign, then recover; the study says how often each stiffness comes within
# its 5 % tolerance and whether its reported 95 % interval holds the truth 95 % of the time.
base: ../recover_stiffness.yaml
twins: 20
seed: 1
jobs: [campaign, recover]
vary:
  errors.stiffness_true: {uniform: [0.8, 1.2], times: errors.stiffness_nominal}
