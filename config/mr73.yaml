# MR-73 Montreal metro car: the 23-DOF ride model of the thesis (Tables 4.1, 4.2, 4.4) in SI units.
# Every value is SI (m, kg, kg·m², N/m, N·s/m, N·m/rad, Hz, m/s). Readings of ambiguous thesis
# spots are explicit parameters; docs/model-notes.md says why each default is what it is.
vehicle:
  car_body:
    mass_kg: 16960.0                 # m_c, car body mass at the reference load (Table 4.1)
    roll_inertia_kg_m2: 54897.0      # I_cr, car body roll inertia about the c.g.
    pitch_inertia_kg_m2: 289909.0    # I_cp, car body pitch inertia about the c.g.
    lateral_share_per_bogie: 0.5     # car has no lateral DOF: this share of m_c moves with each bogie laterally (docs/model-notes.md, Elements 3)
  bogie:
    mass_kg: 3545.0                  # m_b, bogie mass
    roll_inertia_kg_m2: 590.0        # I_br, bogie roll inertia
    pitch_inertia_kg_m2: 11590.0     # I_bp, bogie pitch inertia
  axle:
    mass_kg: 1685.0                  # m_a, unsprung axle assembly mass (axle, motor share, tyres, wheels)
    roll_inertia_kg_m2: 690.0        # I_ar, axle assembly roll inertia
  elastomeric_spring:
    stiffness_n_per_m: 1900000.0     # k_s, secondary elastomeric spring stiffness (2 per bogie)
    damping_n_s_per_m: 9000.0        # c_s, secondary spring damping
  rubber_mount:
    stiffness_n_per_m: 4000000.0     # k_r, axle rubber mount vertical stiffness (4 per axle)
    damping_n_s_per_m: 1900.0        # c_r, rubber mount vertical damping
    radial_stiffness_n_per_m: 12000000.0  # k_r', rubber mount radial (lateral) stiffness, used in eq. 2.15 (docs/model-notes.md, Elements 1)
    radial_damping_n_s_per_m: 590.0  # c_r', rubber mount radial (lateral) damping
  motor_mount:
    stiffness_n_per_m: 3500000.0     # k_m, motor mount vertical stiffness (2 per axle)
    damping_n_s_per_m: 1950.0        # c_m, motor mount vertical damping
    lateral_stiffness_n_per_m: 10500000.0  # k_m', motor mount radial stiffness, acting laterally (docs/model-notes.md, Elements 2)
    lateral_damping_n_s_per_m: 0.0   # not given by the thesis: zero (the only parameter allowed to be 0)
  tyre:
    stiffness_n_per_m: 1350000.0     # k_t, tyre vertical stiffness
    damping_n_s_per_m: 1000.0        # c_t, tyre vertical damping
    lateral_stiffness_n_per_m: 366000.0  # k_t', tyre radial (lateral) stiffness
    lateral_damping_n_s_per_m: 890.0 # c_t', tyre radial (lateral) damping
    radius_m: 0.45                   # r, effective rolling radius (sec. 2.4.3)
  torsion_bar:
    stiffness_n_m_per_rad: 198740.0  # k_θ, anti-roll torsion bar rotational stiffness
    damping_n_m_s_per_rad: 9000.0    # c_θ, torsion bar rotational damping
    lever_m: 0.4875                  # l_t, not given: (a_l + a_r)/2 so the twist ratio is 2 (docs/model-notes.md, Elements 4)
geometry:
  front_spring_x_m: 5.38             # l_1, front elastomeric springs ahead of the car c.g.
  rear_spring_x_m: 5.73              # l_2, rear elastomeric springs behind the car c.g.
  front_spring_from_bogie_m: 0.055   # e_F, springs relative to the front bogie c.g. (eq. 2.16 sign)
  rear_spring_from_bogie_m: 0.034    # e_R, springs relative to the rear bogie c.g.
  spring_left_m: 0.4863              # a_l, left elastomeric spring lateral offset
  spring_right_m: 0.4887             # a_r, right elastomeric spring lateral offset
  motor_mount_left_m: 0.3313         # d_l, left motor mount lateral offset
  motor_mount_right_m: 0.3287        # d_r, right motor mount lateral offset
  rubber_mount_left_m: 0.4863        # c_l, left rubber mounts lateral offset
  rubber_mount_right_m: 0.4887       # c_r, right rubber mounts lateral offset
  tyre_left_m: 0.9983                # b_l, left tyre lateral offset
  tyre_right_m: 0.9957               # b_r, right tyre lateral offset
  mount_below_bogie_cg_m: 0.075      # h_i = h_t, rubber mounts below the bogie c.g. (eqs. 2.6, 2.15; docs/model-notes.md, Elements 5)
  mount_above_axle_cg_m: 0.07        # h_1, rubber mounts above the axle c.g.
  axle_cg_height_m: 0.375            # h, axle c.g. above the track datum
  inner_mount_from_bogie_m: 0.639    # b_1, inner rubber mounts from the bogie c.g.
  outer_mount_from_bogie_m: 0.999    # b_2, outer rubber mounts from the bogie c.g.
  motor_mount_from_bogie_m: 1.597    # b_m, motor mounts from the bogie c.g.
  axle_from_bogie_m: 0.819           # axle from the bogie c.g.: midway between b_1 and b_2 (docs/model-notes.md, Elements 5; track delays only)
load:
  reference_fraction: 1.0            # L_ref: Table 4.1's m_c holds at this passenger load fraction (100 %)
  rated_passenger_mass_kg: 12000.0   # 160 passengers × 75 kg at load fraction 1.0
  max_fraction: 1.5                  # loads above this are rejected as implausible (crush load ≈ 1.5)
operation:
  max_speed_m_per_s: 25.0            # 90 km/h: speeds above are rejected
track:
  enabled: true                      # false switches the track roughness off (wheel lines only)
  psd: power_law                     # power_law, or measured (then profile_csv is used)
  s0_m3: 1.0e-6                      # S0, spatial PSD at n0 (one-sided, m²/(cycle/m))
  n0_cycle_per_m: 0.1                # n0, reference spatial frequency
  waviness: 2.0                      # w, S(n) = S0 (n/n0)^-w
  lr_coherence: 0.5                  # ρ, coherence between the left and right rails (0..1)
  profile_csv: ~                     # measured profile (x_m,left_m,right_m), used when psd: measured
  welch:
    dx_m: 0.13                       # resampling step (the thesis used 0.13 m)
    nfft: 1024                       # Welch segment length (samples)
    overlap: 0.5                     # segment overlap fraction
    window: hann                     # hann, hamming or rectangular
wheels:
  eccentricity_source: table         # table (Table 4.4) or oor_polynomial (eq. 2.23)
  enabled: true                      # false switches unbalance and out-of-roundness off
  phases: independent                # independent (expected value over random wheel angles), given (phase_rad) or aligned (all 0)
  # order: axle 1 left, axle 1 right, ..., axle 4 right (Table 4.4)
  oor_m: [0.00175, 0.00225, 0.0020, 0.00125, 0.0020, 0.00125, 0.0015, 0.0015]
  eccentricity_m: [0.000255, 0.000493, 0.000373, 0.000166, 0.000373, 0.000166, 0.000193, 0.000193]
  phase_rad: [0, 0, 0, 0, 0, 0, 0, 0]  # angle of each tread's OOR peak (and unbalance) at t = 0, used by phases: given
  harmonics: 40                      # OOR harmonics k·f_w kept (those below the analysis band's top are used)
damping:
  model: modal                       # modal (poles moved to modal_ratios, shapes kept) or elements (Table 4.1's dampers as printed)
  modal_ratios:                      # ζ per mode family, in frequency order within the family (Table 4.3)
    car_roll: [0.06]
    car_bogie_lateral: [0.01, 0.01]
    car_vertical: [0.05]
    car_pitch: [0.08]
    bogie_pitch: [0.07, 0.07]
    bogie_vertical: [0.06, 0.08]
    bogie_roll: [0.07, 0.07]
    axle_roll: [0.03, 0.03, 0.07, 0.07]
    axle_vertical: [0.05, 0.05, 0.05, 0.05]
    axle_lateral: [0.01, 0.01, 0.01, 0.01]
operator_point:
  x_m: 5.38                          # operator floor point: over the front springs (x = +l_1)
  y_m: 0.0                           # on the centre line
analysis:
  band_low_hz: 0.5                   # overall and weighted rms band (eqs. 5.1-5.6)
  band_high_hz: 20.0
  comfort_band_low_hz: 4.0           # band rms (sec. 5.2.3)
  comfort_band_high_hz: 8.0
  max_step_hz: 0.02                  # uniform step of the integration grid away from the lightly damped modes (Gregory rule on a mapped grid)
  resolution: 0.25                   # grid step at a lightly damped mode, as a fraction of its half-power half-width ζ·f_n
  weighting: iso_2631                # vertical weighting: ISO 2631-1 Wk, or thesis_eq_5_11 (Hs squared as eq. 5.11 prints it; docs/validation.md)
