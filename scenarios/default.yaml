# The default bench run: a slightly miscalibrated twin, semi-cluttered scene, one pose.
# Keys, units, ranges and defaults: scenarios/README.md.
seed: 42

model:
  mjcf: ../models/twin.xml
  urdf: ../models/twin_nominal.urdf

environment:
  background: semi-cluttered
  torso_yaw_deg: 0
  exposure_ms: 30
  light_scale: 1.0
  shadows: false               # shadows cost ~30 ms per stereo pair on llvmpipe

camera_noise:
  read_sigma: 1.0
  shot_gain: 0.05

sensor_noise:
  motor_angle_sigma_deg: 0.001
  torque_sigma_nm: 0.05

errors:
  joint_offsets_deg: [0.15, -0.1, 0.2, 0.1, -0.15, 0.1, 0.05]
  link_d_errors_mm: [0.4, -0.3, 0.8, -0.5, 0.6, -0.2, 0.3]
  link_a_errors_mm: [0.2, -0.5, 0.3, 0.7, -0.4, 0.5, -0.6]
  docking:
    xyz_mm: [1.0, -0.8, 0.6]
    rpy_deg: [0.1, -0.08, 0.12]
  extrinsics:
    xyz_mm: [0.5, -0.4, 0.3]
    rpy_deg: [0.05, -0.04, 0.05]
  # Gear stiffness (Nm/rad): what the nominal model believes, and what the twin's joints
  # have (+10 %, -15 %, +15 %, -15 %, +20 %, -10 %, +12 %).
  stiffness_nominal: [20000, 20000, 12000, 12000, 6000, 5000, 5000]
  stiffness_true: [22000, 17000, 13800, 10200, 7200, 4500, 5600]
  lateral_stiffness: [0, 0, 0, 0, 0, 0, 0]

poses:
  - head_deg: [0, 30]
    tcp_in_sensor:
      xyz_m: [0.0, 0.03, 0.45]
      rpy_deg: [30, -70, 0]

# Stereo: SGBM as the thesis, then each disparity refined to sub-pixel on its own 5x5
# window (the window method): SGBM's disparities lock toward whole pixels (on the hand
# -0.07 to +0.12 px by the fractional disparity, stripes across the palm), which put
# systematic errors into every registration (this campaign's RMS per TCP axis 0.125 /
# 0.340 / 0.265 mm and 0.148 / 0.101 / 0.133 deg without it, 0.015 / 0.086 / 0.132 mm and
# 0.063 / 0.021 / 0.052 deg with it; the hand model's origin 0.41 -> 0.09 mm off).
#
# The matcher runs on the FK hand box's rows and columns only (`stereo_region: hand-box`;
# stereo 96 -> 56 ms per pose, `twinbench bench pipeline`), since the fine stage ends at a
# stationary point of a robust cost: the few stereo points that change there no longer move
# registrations (RMS per TCP axis on recover_base 0.012 / 0.040 / 0.092 mm, 0.051 / 0.018 /
# 0.026 deg on the whole image, 0.012 / 0.040 / 0.089 mm, 0.052 / 0.017 / 0.026 deg on the
# box; Table 6.2 environments 2-4 no registration 0.5 mm off on either).
#
# The columns near the image's left edge are matched too (`stereo_pad_left`): OpenCV's
# SGBM leaves the leftmost 128 columns (its whole disparity search) unmatched, but a point
# at ~0.45 m (disparity ~81 px) is seen by both cameras from column 81 on. On recover_base
# the poses whose fingers reach the image's left edge were the worst registered (pose 30:
# 4106 hand points, 5796 with it); RMS per TCP axis 0.008 / 0.038 / 0.072 mm and
# 0.043 / 0.014 / 0.018 deg -> 0.009 / 0.030 / 0.062 mm and 0.027 / 0.012 / 0.017 deg. The
# region of the default pose's hand box would start 68 px left of the image (68 columns
# padded).
#
# The refinement runs both ways (`subpixel_symmetric`): each left pixel's disparity is
# averaged with the one its match gets on the right image's own windows, two different
# pixel grids on the same surface whose errors are partly independent. On recover_base
# (seeds 42, 7, 3, 11, 1) the mean of the RMS per TCP axis went 0.0085 / 0.0347 / 0.0618 mm,
# 0.0283 / 0.0136 / 0.0203 deg -> 0.0096 / 0.0304 / 0.0533 mm, 0.0277 / 0.0143 / 0.0207 deg;
# this campaign's 0.017 / 0.110 / 0.084 mm, 0.058 / 0.022 / 0.044 deg -> 0.015 / 0.093 /
# 0.083 mm, 0.052 / 0.024 / 0.037 deg (each with its own model).
perception:
  stereo_region: hand-box
  stereo_pad_left: true
  stereo:
    subpixel_radius_px: 2
    subpixel_symmetric: true

# Registration: the thesis's parameters (scenarios/README.md) except SIFT's contrast (the
# twin's hand texture gives ~16 SIFT keypoints at the thesis's 5, ~200 at 1) and the fine
# stage: GICP, which the ~15 % forearm points the segmentation keeps do not pull off (on the
# default pose 0.40 mm from the truth where point-to-point ICP lands 7.59 mm off;
# `twinbench bench registration` shows both), followed by a refinement pass that pairs only
# points within 2 mm of the model: it drops the stereo's background band at the hand's
# silhouette (10-20 % of the cloud), which in cluttered views pulled registrations mm off
# (Table 6.2 environments 2-5: kept registrations more than 1 mm off 3/8/8/2 -> 0/1/1/1 of
# 30, the worst 1.3-3.8 -> 0.95-1.06 mm; 80 -> 140 ms per registration).
#
# GICP's pairs weigh by a Cauchy loss of scale 0.3 mm (`gicp_robust_scale_m`; the thesis's
# least squares: 0): with GICP's covariances a pair 1.5 mm off along the normals counts as
# much as ~50 pairs at the stereo's 0.2 mm, so a few such pairs steered each registration
# (dropping 1 % of the default pose's cloud moved it 0.031 mm RMS, with the loss 0.011 mm).
# RMS per TCP axis on this campaign 0.015 / 0.085 / 0.126 mm, 0.063 / 0.022 / 0.053 deg ->
# 0.014 / 0.080 / 0.116 mm, 0.054 / 0.023 / 0.054 deg; Table 6.2 environments 2-4 median
# 0.168 / 0.155 / 0.152 -> 0.133 / 0.137 / 0.146 mm, worst 0.556 / 0.385 / 0.534 ->
# 0.348 / 0.392 / 0.448 mm.
registration:
  fine:
    residual: gicp
    refine_distance_m: 0.002
    gicp_robust_scale_m: 0.0003
  sift:
    min_contrast: 1.0
