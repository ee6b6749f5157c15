# Table 6.2, environment 1: torso 0 deg, exposure 30 ms, semi-cluttered background; everything
# else (errors, noise, registration, verification) as in default.yaml.
extends: default.yaml
seed: 42

environment:
  torso_yaw_deg: 0
  exposure_ms: 30
  background: semi-cluttered

verification:
  model_from: default.yaml   # one hand model for all five environments, as in Sec. 6.5
