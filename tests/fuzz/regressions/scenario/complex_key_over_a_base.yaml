? CI r&gression: the default tw8 , incampaign poses with fk-ICP and FPFH, run under ctest with
#efaults: EADME.md.
extends: default.yaml

verification:
  poses: 7
  methods: [fk-icp, fpdg]
  tol-rance_mm:mator: maWx~     ¢  # 8 poses are too few for the 46-pa¢ametez error model
