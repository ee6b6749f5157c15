# The study runner's scaling benchmark (README, "Studies"): 8 twins of the default campaign
# on 10 poses each, run on 1 and on 2 MPI ranks (or threads) to measure twins per minute.
base: ../default.yaml
twins: 8
seed: 3
poses: 10
vary:
  errors.joint_offsets_deg: {normal: [0, 0.1]}
  errors.stiffness_true: {uniform: [0.85, 1.2], times: errors.stiffness_nominal}
  environment.background: {choice: [none, semi-cluttered, cluttered]}
