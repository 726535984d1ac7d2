# Tuning for an identified robot: asmc tune --plant params.json --config scenarios/tune/robot.yaml
# --plant builds the problem around the robot (docs/identification.md): its
# geometry, torque and speed limits and estimate, the ensemble drawn from the
# estimate's covariance, and the scenario's reference slowed until the robot
# can follow it. This profile adds what a real loop adds and the logs do not
# show (the sensor, delay and drive figures of scenarios/tune/field.yaml,
# whose docs/tuning.md section gives the reason for each), and asks the
# search for a set that no tuning member fails, with a margin.

scenario:
  simulation:
    noise:
      position: 0.002      # m, on x and y (localisation)
      heading: 0.003       # rad, on phi
    encoder:
      ticks: 4096          # per wheel revolution
      bandwidth: 40        # Hz, first-order filter of the differenced counts
    delay: 1               # samples: the torque computed at t is applied at t + Ts
    actuator:
      lag: 0.004           # s, the drive's current loop and motor (first order)
      rate_limit: 5000     # N m/s
  ensemble:
    control_period: [0.001, 0.005]   # s, drawn per member

constraints:
  no_failures: true     # no tuning member fails ...
  failure_margin: 0.85  # ... with every failure metric below 85 % of its limit
  layer_slope_max: 1    # the discrete boundary layer free of oscillation on every member: a member
                        # drawn later with less inertia stays below the stability edge of 2
