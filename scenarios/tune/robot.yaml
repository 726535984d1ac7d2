# Tuning for an identified robot: asmc tune --plant params.json --config scenarios/tune/robot.yaml
# --plant builds the problem around the robot (docs/tuning.md, "Tuning for an
# identified robot"): its geometry, torque and speed limits and estimate,
# the ensemble drawn from the estimate's covariance, and the scenario's
# reference slowed until the robot can follow it. This profile asks the
# search for a set that no tuning member fails, with a margin for the
# members validation draws afresh.

constraints:
  no_failures: true     # no tuning member fails ...
  failure_margin: 0.85  # ... with every failure metric below 85 % of its limit
  layer_slope_max: 1    # the discrete boundary layer free of oscillation on every member: a member
                        # drawn later with less inertia stays below the stability edge of 2
