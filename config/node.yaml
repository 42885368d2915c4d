# metro_ride_node parameters (a ROS 2 params file: ros2 run ... --ros-args --params-file config/node.yaml).
# `/**:` applies to the node whatever its name; `/metro_ride:` would apply only to a node named
# metro_ride (the default name; `-r __node:=other` renames it). Values given with -p on the command
# line win over this file. Units: SI (m/s, s, Hz); loads are fractions of the rated passenger load.
/**:
  ros__parameters:
    # Model configuration YAML; empty: the built-in MR-73 configuration (identical to config/mr73.yaml).
    config_path: ""

    # Topics (absolute names; `-r from:=to` remaps them).
    speed_topic: /train/speed            # in:  std_msgs/msg/Float64, train speed, m/s
    load_topic: /train/load              # in:  std_msgs/msg/Float64, passenger load, fraction of rated
    comfort_topic: /ride/comfort         # out: ride_msgs/msg/RideComfort
    rms_topic: /ride/rms                 # out: ride_msgs/msg/RideRms
    modes_topic: /ride/modes             # out: ride_msgs/msg/RideModes (transient local: late joiners get it)
    diagnostics_topic: /diagnostics      # out: diagnostic_msgs/msg/DiagnosticArray
    advice_topic: /ride/advice           # out: ride_msgs/msg/RideAdvice (speed advice, every evaluation)
    exposure_topic: /ride/exposure       # out: ride_msgs/msg/RideExposure (daily exposure A(8), every evaluation)
    imu_topic: /ride/measured/imu        # in:  sensor_msgs/msg/Imu, floor accelerometer behind the operator (best effort)
    measured_topic: /ride/measured       # out: ride_msgs/msg/RideMeasured, measured against predicted, per window
    en12299_topic: /ride/en12299         # out: ride_msgs/msg/RideComfortEn12299, EN 12299 C_C every second, latest zone's N_MV
    bogie_front_imu_topic: /ride/measured/bogie_front/imu  # in: sensor_msgs/msg/Imu, front bogie IMU (optional, best effort)
    bogie_rear_imu_topic: /ride/measured/bogie_rear/imu    # in: sensor_msgs/msg/Imu, rear bogie IMU (optional, best effort)
    tyres_topic: /ride/tyres             # out: ride_msgs/msg/RideTyres, which tyre, every tyres.period_s

    # When to evaluate.
    evaluation_rate_hz: 1.0              # at least one evaluation per period, Hz
    max_evaluation_rate_hz: 10.0         # cap on evaluations triggered by input changes, Hz
    speed_change_threshold_m_per_s: 0.25 # speed change that triggers an evaluation, m/s (0: any)
    load_change_threshold: 0.02          # load change that rebuilds the modal model (0: any)
    stale_timeout_s: 3.0                 # speed STALE after this long without a valid speed, s

    # Operating point before the first messages.
    initial_speed_m_per_s: 0.0
    initial_load_fraction: 1.0

    # Message fields.
    frame_id: operator_floor             # header frame_id of the outputs
    hardware_id: MR-73                   # diagnostic hardware_id

    use_sim_time: false                  # true: stamp with /clock (rosgraph_msgs/msg/Clock), e.g. a replayed bag

    # Speed advice (/ride/advice): the speed band with the lowest predicted Wk-weighted vertical rms
    # at the current load, swept again only when the model load changes.
    advice_min_speed_m_per_s: 8.333333333333334   # lowest speed searched, m/s (30 km/h)
    advice_max_speed_m_per_s: 22.22222222222222   # highest speed searched, m/s (80 km/h; <= the model's max speed)
    advice_step_m_per_s: 0.1388888888888889       # sweep step, m/s (0.5 km/h; at most 1000 speeds)
    advice_band_tolerance: 0.1           # the band keeps speeds within (1 + this) x the lowest rms
    resonance_margin: 0.05               # warn when k*f_w is within 5 % of a lightly damped mode (< 1)
    resonance_harmonics: 2               # wheel harmonics k = 1..2 checked (integer, 1..20)

    # Daily exposure A(8) (/ride/exposure): Wk-weighted vertical rms, k = 1, accumulated between
    # evaluations; a new period starts at the shift start every day.
    exposure_shift_start: "04:00"        # local time HH:MM of the shift start (before the first trains)
    exposure_utc_offset_s: 0.0           # local time minus UTC, s (e.g. -18000.0 for UTC-5, Montreal winter)
    exposure_max_interval_s: 60.0        # a longer interval between evaluations (a /clock jump) adds nothing and WARNs, s
    exposure_caution_lower_m_per_s2: 0.45  # ISO 2631-1 Annex B caution zone (8 h), lower bound, m/s^2
    exposure_caution_upper_m_per_s2: 0.9   # ... upper bound, m/s^2

    # The node as a comfort meter (/ride/measured): ISO 2631-1 metrics of the IMU (ISO 8041-1
    # weighting filters) per window, against the prediction for the operating points of the window.
    measured_window_s: 10.0              # measurement window in the IMU's stamps, s
    measured_margin: 0.25                # above (1 + this) x the predicted worst case is above the bound
    measured_hold_s: 30.0                # above the bound this long: WARN, probable wheel or track defect, s
    measured_harmonics: 4                # wheel harmonics k = 1..4 whose measured lines are checked (1..20)
    imu_gap_limit_s: 0.25                # a longer hole in the IMU stamps restarts the filters, s

    # Which tyre (/ride/tyres, docs/tyres.md): every IMU (floor, and the bogies when fitted)
    # order-tracked against the nominal wheel, each tyre's out-of-roundness and rolling radius.
    tyres:
      min_speed_m_per_s: 5.0             # slowest mean speed over a revolution that is tracked, m/s
      span_s: 600.0                      # estimate from the last this-long of tracked motion, s (60-3600)
      period_s: 60.0                     # an estimate every this-long of IMU stamps, s (1-3600)
      flag_ratio: 1.5                    # harmonic-2 out-of-roundness at least this x configured: flagged (WARN)

    # stdout_format: none                # none, text (one line per evaluation) or json (every published
                                         # message); left unset here so that --demo defaults to text

    # --demo only: the speed/load profile the node feeds itself.
    demo_profile: ""                     # CSV time_s,speed_m_per_s,load_fraction; empty: config/demo_profile.csv
    demo_duration_s: 0.0                 # play the profile in this long, s (time-scaled); 0: real time
    demo_rate_hz: 10.0                   # speed messages per second, Hz
    demo_loop: true                      # start again at the end

    # The fleet link (docs/fleet.md): the outputs also go to a control centre over Zenoh, on
    # metro/<line>/<car_id>/ride/{comfort,rms,exposure,advice,modes,measured}. Off here.
    fleet:
      enabled: false                     # true: start the link (needs line, car_id and connect)
      line: ""                           # the car's line, 1-64 of A-Z a-z 0-9 _ -
      car_id: ""                         # the car's id on its line, same characters
      mode: client                       # client (through one router at a time) or peer
      keystore: ""                       # make_keystore.sh's directory: mutual TLS and access
                                         # control (tls/ endpoints); empty: plain TCP
      # connect: ['tcp/10.77.0.1:7447']  # Zenoh endpoints (tcp/, or tls/ with a keystore);
                                         # required when enabled; left
                                         # unset here because an empty list has no type
