# A twinbench dataset (README "Datasets"): angles in rad, lengths in m, torques in Nm;
# poses as row-major 4x4 matrices.
format: twinbench.dataset/1
source: "twinbench record scenarios/default.yaml (seed 42), one pose: the fuzz seed"
scenario: ""
image_size: [780, 580]
cameras:
  left: {fx: 732.49999999999989, fy: 732.49999999999989, cx: 389.5, cy: 289.5, distortion_model: none, distortion: []}
  right: {fx: 732.49999999999989, fy: 732.49999999999989, cx: 389.5, cy: 289.5, distortion_model: none, distortion: []}
  right_in_left: {matrix: [1, 0, 0, 0.050000000000000003, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
  rectified: true
robot:
  urdf: "models/twin_nominal.urdf"
  camera_link: sensor
  tcp_link: tcp
  torso_joint: torso_yaw
  head_joints: [head_pan, head_tilt]
  arm_joints: [arm1, arm2, arm3, arm4, arm5, arm6, arm7]
  stiffness_nominal_nm_per_rad: [20000, 20000, 12000, 12000, 6000, 5000, 5000]
hand:
  model: ""
frames_per_sample: 1
tracker:
  T_headtarget_J: {matrix: [0.99497417909232155, -0.00024727495699664731, -0.10013152248246593, 0.035979836425169553, 0.00025266955362462235, 0.99999996723061013, 4.1193149802901119e-05, -0.010022041284488222, 0.10013150901518303, -6.6286307498775177e-05, 0.99497420896647792, -0.1574202188372788, 0, 0, 0, 1]}
  T_handtarget_tcp: {matrix: [-0.0022998729960404685, 0.00022136222319950327, -0.99999733078792175, -0.044986743780680079, 0.054034518766822213, 0.99853906354126809, 9.6766554781663183e-05, -0.0064315856206640003, 0.99853641964919859, -0.054034151986445456, -0.0023084742289337795, -0.047260953220727688, 0, 0, 0, 1]}
