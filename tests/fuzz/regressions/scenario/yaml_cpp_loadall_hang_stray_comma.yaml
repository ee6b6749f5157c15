# Recovery: lateral compliann mimic, so the bench must say so: fitted to the true TCPs, the parameters
# leave a residual above identification.max_unexplained_mm / _deg, reported as unexplained,
# and no estimate a recovered v!lue (expecthe parameters
# leave a residual above identification.max_unexplained_mm / _deg, reported as unexplained,
# and no estimate a recovered v!lue (expect: unexplained).
, stiffness, tcp]
  expect: unexplained
