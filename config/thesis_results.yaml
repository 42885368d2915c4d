# The thesis's results that the model can be compared with (shared/seed/ride-thesis.txt), each with
# its section, table or figure and, for a qualitative verdict, the thesis's own wording.
#
# This file is the one source of these facts: `metro_ride validate` (src/validate/) compares every
# entry with the model and writes docs/validation.md, the study's summary (src/study_report/)
# takes its sec. 6.3 wording and Fig. 5.17 reductions from here, and a unit test checks that
# src/modal/mod.rs's THESIS_TABLE_4_3 holds the same numbers as `table_4_3` below.
#
# The thesis text carries no numbers for Figs. 5.1-5.17 beyond the ones quoted in its prose (the
# bar charts are not in the text), so the speed and load results are directions, and the design
# results are the percentages and directions the prose states.
#
# Conventions
# - change (%): 100 · (rms at the level / rms of the nominal design − 1), at 60 km/h, 100 % load;
#   negative = the rms falls. Levels are 80 and 120 (% of nominal).
# - reduction (%) of the optimal set: 100 · (1 − rms of the optimal set / nominal rms); positive =
#   the rms falls (the thesis's "decrease by").
# - axes: vertical (operator floor point, m/s²), roll, pitch (car body, rad/s²); measures: overall
#   (unweighted 0.5-20 Hz), weighted (Wk / We, 0.5-20 Hz), band (unweighted 4-8 Hz).
# - claim: percent (the stated signed change), up_to (a change of the stated sign no larger than
#   the value), more_than (of the stated sign and at least the value), increase, decrease, small
#   ("little", "no", "very small" or "minimal" change), changes (a change either way: "is
#   affected by"), larger_than (the change is larger than that of the `other_*` selector's in the
#   claim's `direction`: `decrease` = the rms falls more, `increase` = it rises more, `either` =
#   the magnitude of change is larger).
# - reading: which reading of an ambiguous sentence the value uses; `alternative` records the other.

source: ride-thesis.txt

# ---------------------------------------------------------------------------------------- ch. 2
# Table 2.1 (sec. 2.4.2): the equivalent mass eccentricity of an out-of-round tread (semi-ellipse
# and semi-circle, mass centre found in AUTOCAD), in mm, and its fit, eq. 2.23:
# e = 0.0088 OOR² + 0.0281 OOR − 0.0064 (mm). Table 4.4 gives the MR-73-2A tyres' eccentricities
# separately; they are 3.5-4.8 times these for the same OOR.
table_2_1:
  section: "2.4.2, Table 2.1, eq. 2.23"
  rows:
    - {oor_mm: 0.625, eccentricity_mm: 0.0150}
    - {oor_mm: 0.875, eccentricity_mm: 0.0248}
    - {oor_mm: 1.00,  eccentricity_mm: 0.0303}
    - {oor_mm: 1.25,  eccentricity_mm: 0.0422}
    - {oor_mm: 1.50,  eccentricity_mm: 0.0554}
    - {oor_mm: 1.75,  eccentricity_mm: 0.0698}
    - {oor_mm: 2.00,  eccentricity_mm: 0.0852}
    - {oor_mm: 2.25,  eccentricity_mm: 0.102}
    - {oor_mm: 2.50,  eccentricity_mm: 0.119}
    - {oor_mm: 2.75,  eccentricity_mm: 0.137}

# ---------------------------------------------------------------------------------------- ch. 4
# Table 4.3 (sec. 4.2): natural frequency, damped natural frequency, damping ratio and the frequency
# of predominant vibration in the measured data (null where the table has "† not available").
# `family` names the mode family of src/modal.rs; `label` is the table's wording.
table_4_3:
  section: "4.2, Table 4.3"
  rows:
    - {family: car_roll,          label: "Car roll",                  natural_hz: 1.05,  damped_hz: 1.04,  damping_ratio: 0.06, measured_hz: 1.03}
    - {family: car_bogie_lateral, label: "Car and Bogie lateral",     natural_hz: 1.55,  damped_hz: 1.55,  damping_ratio: 0.01, measured_hz: null}
    - {family: car_bogie_lateral, label: "Car and Bogie lateral",     natural_hz: 1.55,  damped_hz: 1.55,  damping_ratio: 0.01, measured_hz: null}
    - {family: car_vertical,      label: "Car vertical",              natural_hz: 2.33,  damped_hz: 2.32,  damping_ratio: 0.05, measured_hz: 2.4}
    - {family: car_pitch,         label: "Car pitch",                 natural_hz: 2.93,  damped_hz: 2.92,  damping_ratio: 0.08, measured_hz: 2.9}
    - {family: bogie_pitch,       label: "Bogie pitch (Front)",       natural_hz: 4.54,  damped_hz: 4.53,  damping_ratio: 0.07, measured_hz: 4.5}
    - {family: bogie_pitch,       label: "Bogie pitch (Rear)",        natural_hz: 4.55,  damped_hz: 4.54,  damping_ratio: 0.07, measured_hz: 4.5}
    - {family: bogie_vertical,    label: "Bogie vertical (Front)",    natural_hz: 6.27,  damped_hz: 6.26,  damping_ratio: 0.06, measured_hz: 6.0}
    - {family: bogie_vertical,    label: "Bogie vertical (Rear)",     natural_hz: 6.71,  damped_hz: 6.68,  damping_ratio: 0.08, measured_hz: 6.0}
    - {family: bogie_roll,        label: "Bogie roll (Front)",        natural_hz: 9.77,  damped_hz: 9.74,  damping_ratio: 0.07, measured_hz: 10.0}
    - {family: bogie_roll,        label: "Bogie roll (Rear)",         natural_hz: 9.79,  damped_hz: 9.77,  damping_ratio: 0.07, measured_hz: 10.0}
    - {family: axle_roll,         label: "Axle roll (i = 1, 2)",      natural_hz: 16.41, damped_hz: 16.39, damping_ratio: 0.03, measured_hz: 18.0}
    - {family: axle_roll,         label: "Axle roll (i = 1, 2)",      natural_hz: 16.41, damped_hz: 16.39, damping_ratio: 0.03, measured_hz: 18.0}
    - {family: axle_vertical,     label: "Axle vertical (i = 1, 2)",  natural_hz: 21.93, damped_hz: 21.91, damping_ratio: 0.05, measured_hz: 10.0}
    - {family: axle_vertical,     label: "Axle vertical (i = 1, 2)",  natural_hz: 21.94, damped_hz: 21.91, damping_ratio: 0.05, measured_hz: 10.0}
    - {family: axle_roll,         label: "Axle roll (i = 3, 4)",      natural_hz: 25.17, damped_hz: 25.11, damping_ratio: 0.07, measured_hz: 18.0}
    - {family: axle_roll,         label: "Axle roll (i = 3, 4)",      natural_hz: 25.17, damped_hz: 25.11, damping_ratio: 0.07, measured_hz: 18.0}
    - {family: axle_vertical,     label: "Axle vertical (i = 3, 4)",  natural_hz: 26.63, damped_hz: 26.59, damping_ratio: 0.05, measured_hz: 10.0}
    - {family: axle_vertical,     label: "Axle vertical (i = 3, 4)",  natural_hz: 26.62, damped_hz: 26.59, damping_ratio: 0.05, measured_hz: 10.0}
    - {family: axle_lateral,      label: "Axle lateral (i = 1, 2)",   natural_hz: 32.52, damped_hz: 32.52, damping_ratio: 0.01, measured_hz: null}
    - {family: axle_lateral,      label: "Axle lateral (i = 1, 2)",   natural_hz: 32.52, damped_hz: 32.52, damping_ratio: 0.01, measured_hz: null}
    - {family: axle_lateral,      label: "Axle lateral (i = 3, 4)",   natural_hz: 37.29, damped_hz: 37.29, damping_ratio: 0.01, measured_hz: null}
    - {family: axle_lateral,      label: "Axle lateral (i = 3, 4)",   natural_hz: 37.29, damped_hz: 37.29, damping_ratio: 0.01, measured_hz: null}

# Mode frequencies the prose states (they differ from Table 4.3 in places). `table_row` is the
# Table 4.3 row (1-based, in frequency order) the statement is about, so it is compared with the
# model's mode of that rank, as the table is; `family` is that row's family;
# `quantity` is natural or damped; `source: model` is the thesis's computed value, `measured` its
# reading of the field data. `parameter`/`level` (when given): the design parameter at that level
# (60 km/h design point is irrelevant here: modes depend on the load only, 100 %).
mode_statements:
  - {section: "4.2", family: car_vertical, table_row: 4, quantity: damped, hz: 2.32, source: model,
     wording: "Car body bounce, roll and pitch modes occur at 2.32 Hz, 1.04 Hz and 2.91 Hz, respectively"}
  - {section: "4.2", family: car_roll, table_row: 1, quantity: damped, hz: 1.04, source: model,
     wording: "Car body bounce, roll and pitch modes occur at 2.32 Hz, 1.04 Hz and 2.91 Hz, respectively"}
  - {section: "4.2", family: car_pitch, table_row: 5, quantity: damped, hz: 2.91, source: model,
     wording: "Car body bounce, roll and pitch modes occur at 2.32 Hz, 1.04 Hz and 2.91 Hz, respectively",
     note: "Table 4.3 gives f_d = 2.92 Hz"}
  - {section: "4.2", family: car_vertical, table_row: 4, quantity: natural, hz: 2.4, source: measured,
     wording: "which correspond reasonably well with those identified from the experimental data (2.4, 1.2 and 3 Hz)"}
  - {section: "4.2", family: car_roll, table_row: 1, quantity: natural, hz: 1.2, source: measured,
     wording: "which correspond reasonably well with those identified from the experimental data (2.4, 1.2 and 3 Hz)",
     note: "Table 4.3 gives 1.03 Hz as the measured car roll frequency and sec. 3.3 'near 1 Hz'; the two readings differ by 16 %"}
  - {section: "4.2", family: car_pitch, table_row: 5, quantity: natural, hz: 3.0, source: measured,
     wording: "which correspond reasonably well with those identified from the experimental data (2.4, 1.2 and 3 Hz)"}
  - {section: "4.2", family: bogie_vertical, table_row: 8, quantity: damped, hz: 6.25, source: model,
     wording: "The vertical vibration modes of the front and rear bogie were observed to occur at 6.25 Hz and 6.68 Hz, respectively"}
  - {section: "4.2", family: bogie_vertical, table_row: 9, quantity: damped, hz: 6.68, source: model,
     wording: "The vertical vibration modes of the front and rear bogie were observed to occur at 6.25 Hz and 6.68 Hz, respectively"}
  - {section: "4.2", family: bogie_roll, table_row: 10, quantity: damped, hz: 9.75, source: model,
     wording: "The two bogies exhibit very similar roll and pitch mode frequencies, computed as 9.75 and 4.53 Hz, respectively"}
  - {section: "4.2", family: bogie_pitch, table_row: 6, quantity: damped, hz: 4.53, source: model,
     wording: "The two bogies exhibit very similar roll and pitch mode frequencies, computed as 9.75 and 4.53 Hz, respectively"}
  - {section: "4.2", family: axle_vertical, table_row: 14, quantity: natural, hz: 21.9, source: model,
     wording: "bounce modes of axles attached to front and rear bogies occur at 21.9 Hz and 26.5 Hz, respectively"}
  - {section: "4.2", family: axle_vertical, table_row: 18, quantity: natural, hz: 26.5, source: model,
     wording: "bounce modes of axles attached to front and rear bogies occur at 21.9 Hz and 26.5 Hz, respectively",
     note: "Table 4.3 gives 26.62-26.63 Hz"}
  - {section: "4.2", family: axle_roll, table_row: 12, quantity: natural, hz: 16.4, source: model,
     wording: "while the axle roll modes occur at 16.4 Hz and 25.1 Hz"}
  - {section: "4.2", family: axle_roll, table_row: 16, quantity: natural, hz: 25.1, source: model,
     wording: "while the axle roll modes occur at 16.4 Hz and 25.1 Hz",
     note: "Table 4.3 gives f_n 25.17, f_d 25.11 Hz"}
  - {section: "4.2", family: axle_lateral, table_row: 20, quantity: natural, hz: 32.52, source: model,
     wording: "front and rear bogie axles lateral modes occur at frequencies of 37.28 Hz and 32.52 Hz, respectively",
     note: "the text gives the front axles 37.28 Hz and the rear 32.52 Hz, Table 4.3 the reverse; rows compare by frequency only"}
  - {section: "4.2", family: axle_lateral, table_row: 22, quantity: natural, hz: 37.28, source: model,
     wording: "front and rear bogie axles lateral modes occur at frequencies of 37.28 Hz and 32.52 Hz, respectively"}
  - {section: "6.3 bullet 4", family: bogie_pitch, table_row: 6, quantity: natural, hz: 4.5, source: model,
     wording: "which is near the bogie pitch mode (4.5 Hz) and bogie bounce mode (6.7 Hz)"}
  - {section: "6.3 bullet 4", family: bogie_vertical, table_row: 9, quantity: natural, hz: 6.7, source: model,
     wording: "which is near the bogie pitch mode (4.5 Hz) and bogie bounce mode (6.7 Hz)",
     note: "the text calls 6.7 Hz the bogie bounce mode; in Table 4.3 it is the rear bogie's (6.71 Hz)"}
  - {section: "5.3.4", family: car_roll, table_row: 1, quantity: natural, hz: 1.04, source: model,
     wording: "Car roll moment of inertia affects the car roll frequency (1.04 Hz)",
     note: "Table 4.3 gives f_n 1.05, f_d 1.04 Hz"}
  - {section: "5.3.4", family: car_roll, table_row: 1, quantity: natural, hz: 0.95, source: model,
     parameter: car_roll_inertia, level: 120,
     wording: "With increasing inertia, natural frequency reduces to 0.95 Hz at 120% of reference car roll inertia"}
  - {section: "5.3.8", family: bogie_vertical, table_row: 8, quantity: natural, hz: 6.0, source: model,
     parameter: bogie_mass, level: 120,
     wording: "due to 20% increase in bogie mass, bogie vertical mode natural frequency becomes same as tire rolling frequency (near 6 Hz)"}

# Peak frequencies the chapter-4 text states for its figures (Figs. 4.1-4.20), as printed: `hz` are
# strings so the printed digits give the reading precision (half a unit of the last digit: "2.3"
# ± 0.05 Hz, "6" ± 0.5 Hz). `quantity` is what the figure shows:
#   transmissibility   |q/z_o| to identical vertical inputs at all eight wheels (sec. 4.2.1)
#   track              acceleration PSD due to the track roughness alone (sec. 4.3, 60 km/h)
#   unbalance          acceleration PSD due to the wheels' mass unbalance alone (sec. 4.4)
#   non_uniformity     acceleration PSD due to the tyres' radius variations alone (sec. 4.5)
#   excitation         the tyres' radius variation as an effective input (Fig. 4.11; no body)
#   total              track and wheel defects together (sec. 4.6, the figures against the field data)
# `bodies`: car, front-bogie, rear-bogie, axle1..axle4 (the figures' "front bogie", "front axle");
# `axis`: vertical, roll or pitch. `reading: each` = every listed body shows every peak (a row per
# body and peak); `any` = "the responses exhibit peaks at ..." without saying which (a row per
# peak, the nearest peak of any listed body's curve). `source: measured` = the field data's peak.
# `untestable` (when given): why no rigid 23-DOF model can show that peak (the row says so).
figure_peaks:
  - {section: "4.2.1", figure: "4.1", quantity: transmissibility, bodies: [car, front-bogie, axle1], axis: vertical,
     reading: any, source: model, hz: ["2.3", "6"],
     wording: "Figure 4.1 presents the magnitude transfer function of car body, front bogie and front axle in the vertical mode, which reveals peak magnitudes near the car bounce and bogie bounce frequencies of 2.3 and 6 Hz, respectively"}
  - {section: "4.2.1", figure: "4.1", quantity: transmissibility, bodies: [car], axis: vertical,
     reading: each, source: model, hz: ["2.3"],
     wording: "The peak magnitude of car body response at the frequency of 2.3 Hz is higher than those of the bogie and the axle"}
  - {section: "4.2.1", figure: "4.1", quantity: transmissibility, bodies: [front-bogie, axle1], axis: vertical,
     reading: each, source: model, hz: ["6"],
     wording: "The bogie and axle responses show near identical magnitudes at a frequency of 6 Hz (vertical mode resonance of the bogie)"}
  - {section: "4.2.1", figure: "4.1", quantity: transmissibility, bodies: [axle1], axis: vertical,
     reading: each, source: model, hz: ["21"],
     wording: "The axle bounce response also reveals a small magnitude peak near 21 Hz, which corresponds to the front axle roll mode"}
  - {section: "4.2.1", figure: "4.2", quantity: transmissibility, bodies: [car, front-bogie, axle1], axis: roll,
     reading: any, source: model, hz: ["1", "2.3", "9.7", "21"],
     wording: "The responses exhibit peaks near 1, 2.3, 9.7, and 21 Hz, which correspond to resonant frequencies associated with car body roll, car body vertical, bogie roll and axle roll modes, respectively"}
  - {section: "4.2.1", figure: "4.2", quantity: transmissibility, bodies: [car], axis: roll,
     reading: each, source: model, hz: ["1", "2.3"],
     wording: "The magnitude of car body roll transfer function near the roll mode frequency (1 Hz) is significantly larger ... The car body roll response near its vertical mode frequency (2.3 Hz) is also considerably large"}
  - {section: "4.2.1", figure: "4.2", quantity: transmissibility, bodies: [front-bogie, axle1], axis: roll,
     reading: any, source: model, hz: ["9", "16"],
     wording: "Strong couplings are also evident in bogie and axle roll response as it is evident from their comparable peak magnitudes at frequencies of 9 Hz and 16 Hz, corresponding to bogie and axle roll modes, respectively",
     note: "the same paragraph gives 9.7 and 21 Hz for these two modes"}
  - {section: "4.2.1", figure: "4.3", quantity: transmissibility, bodies: [car, front-bogie], axis: pitch,
     reading: any, source: model, hz: ["2.3", "2.9", "4.5", "6", "26.6"],
     wording: "The responses exhibit peaks at 2.3, 2.9, 4.5, 6 and 26.6 Hz, which correspond to resonant frequencies associated with car body vertical, car body pitch, bogie pitch, bogie vertical and axle vertical modes"}
  - {section: "4.2.1", figure: "4.3", quantity: transmissibility, bodies: [car], axis: pitch,
     reading: each, source: model, hz: ["2.3", "2.9", "6"],
     wording: "Car pitch transfer function shows small magnitude peaks around 2.3 and 2.9 Hz, corresponding to car bounce and car pitch modes respectively. Peak response at 6 Hz is also visible in car pitch transfer function"}
  - {section: "4.2.1", figure: "4.3", quantity: transmissibility, bodies: [front-bogie], axis: pitch,
     reading: each, source: model, hz: ["2.3", "4.5", "6", "26.6"],
     wording: "Bogie pitch transfer function demonstrates strong coupling between car bounce and bogie pitch modes, which is evident from high magnitude peaks appearing at 2.3 and 4.5 Hz ... Bogie response also reveals peaks at 6 Hz and 26.6 Hz, corresponding to bogie and axle bounce modes, respectively"}
  - {section: "4.3", figure: "4.5", quantity: track, bodies: [car, front-bogie, axle1], axis: vertical,
     reading: each, source: model, hz: ["2.3", "6.25"],
     wording: "The vertical acceleration response of the car body, bogie and axle clearly show large peaks corresponding to vertical mode resonances of the car (2.3 Hz) and the bogie (6.25 Hz)"}
  - {section: "4.3", figure: "4.5", quantity: track, bodies: [front-bogie, axle1], axis: vertical,
     reading: each, source: model, hz: ["2.9", "4.5"],
     wording: "The responses also exhibit peaks corresponding to car and bogie pitch modes (2.9 and 4.5 Hz). These peaks are particularly evident in the bogie and axle acceleration responses"}
  - {section: "4.3", figure: "4.5", quantity: track, bodies: [front-bogie, axle1], axis: vertical,
     reading: any, source: model, hz: ["21"],
     wording: "Both the bogie and axle vertical responses also exhibit secondary peaks in the 16-26 Hz range. A relatively larger magnitude peak is observed near the axle vertical mode frequency of 21 Hz"}
  - {section: "4.3", figure: "4.5", quantity: track, bodies: [axle1], axis: vertical,
     reading: each, source: model, hz: ["16", "26"],
     wording: "The axle acceleration response also exhibit peaks near its roll mode frequency (16 Hz) and vertical mode frequency of rear bogie axles (26 Hz)"}
  - {section: "4.3", figure: "4.6", quantity: track, bodies: [car, front-bogie, axle1], axis: roll,
     reading: any, source: model, hz: ["9.7", "16.4"],
     wording: "The results show considerably higher magnitudes of roll acceleration at relatively higher frequencies of 9.7 and 16.4 Hz, corresponding to bogie and axle roll resonant frequencies, respectively"}
  - {section: "4.3", figure: "4.6", quantity: track, bodies: [car], axis: roll,
     reading: each, source: model, hz: ["1", "2.3", "9.7"],
     wording: "Car body roll response reveals high magnitude near 1 Hz with other peaks visible at 2.3 Hz and 9.7 Hz with decreasing order of magnitudes, respectively"}
  - {section: "4.3", figure: "4.6", quantity: track, bodies: [front-bogie], axis: roll,
     reading: each, source: model, hz: ["1", "9.7", "25.2"],
     wording: "The bogie acceleration response shows high roll response at 1, 9.7 and 25.2 Hz, corresponding to car body roll, bogie roll and axle roll resonant frequencies, respectively"}
  - {section: "4.3", figure: "4.6", quantity: track, bodies: [axle1], axis: roll,
     reading: each, source: model, hz: ["1", "9.7", "16.4", "25.2"],
     wording: "The axle roll response reveal major peaks at 1, 9.7, 16.4 and 25.2 Hz, which correspond to car body roll, bogie roll, front axle roll and rear bogie's axle roll modes",
     note: "the text also reads the field data's front axle roll mode as 16-18 Hz, a range, not a peak"}
  - {section: "4.3", figure: "4.7", quantity: track, bodies: [car], axis: pitch,
     reading: each, source: model, hz: ["2.3", "2.9", "4.5", "6.3"],
     wording: "The car body pitch acceleration response exhibit peaks near 2.3, 2.9, 4.5 and 6.3 Hz, corresponding to car body vertical, car body pitch, bogie pitch and bogie vertical modes, respectively"}
  - {section: "4.3", figure: "4.7", quantity: track, bodies: [front-bogie], axis: pitch,
     reading: each, source: model, hz: ["4.5", "9.6", "16.4", "21.9"],
     wording: "Bogie pitch acceleration response reveals single large peak at 4.5 Hz, which corresponds to bogie pitch mode. The response peaks of considerably smaller magnitudes are also observed at 9.6, 16.4 and 21.9 Hz"}
  - {section: "4.4", figure: "4.8", quantity: unbalance, bodies: [car], axis: vertical,
     reading: each, source: model, hz: ["6"],
     wording: "Force due to mass-unbalance is modeled by a deterministic function with a single frequency component occurring at tire angular frequency of 6 Hz. The response PSD thus exhibits a single peak at 6 Hz"}
  - {section: "4.4", figure: "4.9", quantity: unbalance, bodies: [axle1], axis: vertical,
     reading: each, source: model, hz: ["6"],
     wording: "The response PSD thus exhibits a single peak at 6 Hz. The unbalance force directly affects the axle response which is clear from the high magnitude peak appearing in axle vertical response"}
  - {section: "4.5", figure: "4.11", quantity: excitation, bodies: [], axis: vertical,
     reading: any, source: model, hz: ["6"],
     wording: "The acceleration PSD, derived at a forward speed of 60km/h, reveals peaks at 6 Hz and at frequency multiples of tire angular frequency of 6 Hz"}
  - {section: "4.5", figure: "4.12", quantity: non_uniformity, bodies: [car, front-bogie, axle1], axis: vertical,
     reading: each, source: model, hz: ["6"],
     wording: "The vertical acceleration responses of the car body, bogie and axle reveal high magnitude peaks at 6 Hz, which corresponds to the primary component of the excitation force"}
  - {section: "4.5", figure: "4.12", quantity: non_uniformity, bodies: [front-bogie, axle1], axis: vertical,
     reading: each, source: model, hz: ["2.3", "2.9"],
     wording: "Both bogie and axle responses reveal peaks near car body vertical (2.3 Hz) and car body pitch (2.9 Hz) mode frequencies",
     untestable: "the thesis spreads the tyres' radius variation into a broadband PSD (Fig. 4.11) whose tails excite the resonances below the rolling frequency; the model's out-of-roundness is lines at k·f_w (k ≥ 1) alone, which cannot put a peak below f_w"}
  - {section: "4.5", figure: "4.12", quantity: non_uniformity, bodies: [axle1], axis: vertical,
     reading: each, source: model, hz: ["4.5"],
     wording: "while the axle response shows an additional peak at bogie pitch resonant frequency (4.5 Hz)",
     untestable: "the thesis spreads the tyres' radius variation into a broadband PSD (Fig. 4.11) whose tails excite the resonances below the rolling frequency; the model's out-of-roundness is lines at k·f_w (k ≥ 1) alone, which cannot put a peak below f_w"}
  - {section: "4.6", figure: "4.13", quantity: total, bodies: [car], axis: vertical,
     reading: each, source: model, hz: ["2.3", "6"],
     wording: "The measured as well as experimental car body responses show high magnitude peaks near 2.3 and 6 Hz, which are the vertical mode natural frequencies of car body and bogie",
     note: "'measured as well as experimental' read as the model and the measurement (both are compared in Fig. 4.13)"}
  - {section: "4.6", figure: "4.13", quantity: total, bodies: [car], axis: vertical,
     reading: each, source: measured, hz: ["10"],
     wording: "During experiments conducted on the metro vehicle it was determined that the vertical bending mode of the car body occurs near 10 Hz. Although the model vertical responses do not show peaks around 10 Hz, the experimental results show a number of peaks in the 10-15 Hz range",
     untestable: "a bending mode of the car body frame: the model's car body is rigid (23 rigid-body DOFs)"}
  - {section: "4.6", figure: "4.16", quantity: total, bodies: [car], axis: roll,
     reading: each, source: model, hz: ["1.04"],
     wording: "The model results for car body roll response (Fig. 4.16) reveals peak at 1.04 Hz, corresponding to the resonant frequency of car body roll mode"}
  - {section: "4.6", figure: "4.17-4.18", quantity: total, bodies: [front-bogie, axle1], axis: roll,
     reading: each, source: model, hz: ["1", "4.5", "6", "9.6", "16.4", "26.6"],
     wording: "Peaks near 1, 4.5, 6, 9.6, 16.4 and 26.6 Hz could be observed in both the model and experimental acceleration response PSD of bogie (Fig.4.17) and axle roll (Fig. 4.18), these peaks correspond to car body roll, bogie pitch, bogie vertical, bogie roll, axle roll and axle vertical modes, respectively"}
  - {section: "4.6", figure: "4.19", quantity: total, bodies: [car], axis: pitch,
     reading: each, source: model, hz: ["2.3", "3", "4.5", "6.7"],
     wording: "Car body pitch model response peaks near 2.3, 3, 4.5 and 6.7 Hz, corresponding to car vertical, car pitch, bogie pitch and bogie vertical modes, respectively"}
  - {section: "4.6", figure: "4.19", quantity: total, bodies: [car], axis: pitch,
     reading: each, source: measured, hz: ["4.5", "6"],
     wording: "while the experimental response reveals higher magnitude peaks at 4.5, 6 and 10 Hz"}
  - {section: "4.6", figure: "4.19", quantity: total, bodies: [car], axis: pitch,
     reading: each, source: measured, hz: ["10"],
     wording: "while the experimental response reveals higher magnitude peaks at 4.5, 6 and 10 Hz ... The same trend could also be seen in the car pitch response (Fig. 4.19), attributed to frame bending",
     untestable: "a bending mode of the car body frame: the model's car body is rigid (23 rigid-body DOFs)"}
  - {section: "4.6", figure: "4.20", quantity: total, bodies: [front-bogie], axis: pitch,
     reading: each, source: model, hz: ["4.5", "6.2"],
     wording: "The analytical response shows major response peaks at 4.5 and 6.2 Hz, corresponding to bogie pitch and bogie bounce modes respectively"}
  - {section: "4.6", figure: "4.20", quantity: total, bodies: [front-bogie], axis: pitch,
     reading: each, source: model, hz: ["16", "21"],
     wording: "Peaks of relatively smaller magnitude when compared with experimental results could also be observed near 16 and 21 Hz, corresponding to axle roll and bounce modes, respectively"}

# Mode shifts the text states for a design parameter's change (secs. 5.3.7, 5.3.12, 5.3.13,
# 5.3.15): the modes meant (`families`, a mode counting when any of its families is listed, and/or
# `band_hz` on the nominal natural frequency), `quantity` natural (f_n) or damping_ratio (ζ), and
# `claim`: increase, decrease, changes ("affects") or small ("minimal affect"), at each of `levels`
# (% of nominal; "due to increase in" = 120). Modes pair with the nominal ones by rank in frequency
# order, as Table 4.3's rows do.
mode_shifts:
  - {section: "5.3.7", parameter: spring_damping, levels: [80, 120], quantity: damping_ratio,
     families: [car_roll, car_vertical, car_pitch, bogie_pitch, bogie_vertical, bogie_roll], claim: changes,
     wording: "Due to change in damping, damping ratios are affected. Elastomeric spring damping affects damping ratios of car and bogie modes, where the most affected are car and bogie vertical modes among them"}
  - {section: "5.3.7", parameter: spring_damping, levels: [80, 120], quantity: natural, claim: small,
     wording: "Due to damping changes there is minimal affect on natural frequencies"}
  - {section: "5.3.12", parameter: rubber_mount_damping, levels: [120], quantity: damping_ratio, band_hz: [10.0, 40.0], claim: increase,
     wording: "Due to increase in rubber mount damping there is an increase in damping ratios of modes occurring at frequencies above 10 Hz"}
  - {section: "5.3.12", parameter: rubber_mount_damping, levels: [120], quantity: damping_ratio, families: [bogie_pitch], band_hz: [0.0, 10.0], claim: increase,
     wording: "Bogie pitch is the only mode below 10 Hz whose damping ratio also increases"}
  - {section: "5.3.13", parameter: axle_mass, levels: [80, 120], quantity: natural,
     families: [axle_roll, axle_vertical, axle_lateral, bogie_vertical, bogie_pitch], claim: changes,
     wording: "Axle mass affects axle mode natural frequencies along with bogie vertical and bogie pitch mode natural frequency"}
  - {section: "5.3.13", parameter: axle_mass, levels: [120], quantity: damping_ratio,
     families: [car_roll, car_bogie_lateral, car_vertical, car_pitch, bogie_pitch, bogie_vertical, bogie_roll], band_hz: [0.0, 10.0], claim: decrease,
     wording: "Due to increase in axle mass there is decrease in damping ratios of lower frequency modes (car and bogie modes)"}
  - {section: "5.3.13", parameter: axle_mass, levels: [120], quantity: damping_ratio,
     families: [axle_roll, axle_vertical, axle_lateral], band_hz: [10.0, 40.0], claim: increase,
     wording: "and increase in damping ratios of axle modes which occur at frequencies above 10 Hz"}
  - {section: "5.3.15", parameter: tyre_stiffness, levels: [120], quantity: natural, band_hz: [1.0, 16.0], claim: increase,
     wording: "Due to change in tire stiffness there is prominent change in natural frequencies and damping ratios corresponding to modes in the frequency range 1-16 Hz. With increase in tire stiffness there is increase in natural frequencies and decrease in damping ratios"}
  - {section: "5.3.15", parameter: tyre_stiffness, levels: [120], quantity: damping_ratio, band_hz: [1.0, 16.0], claim: decrease,
     wording: "Due to change in tire stiffness there is prominent change in natural frequencies and damping ratios corresponding to modes in the frequency range 1-16 Hz. With increase in tire stiffness there is increase in natural frequencies and decrease in damping ratios"}

# The tyre rolling ("angular speed") frequency f_w the thesis states at a speed. With its tyre
# radius r these imply r = v/(2π f_w) = 0.442-0.491 m, so the statements are not consistent with
# one radius; the model uses vehicle.tyre.radius_m (the thesis's r = 0.45 m, sec. 2.4.3).
# `precision_hz`: half a unit of the last digit the text prints ("6 Hz": 0.5, "4.5 Hz": 0.05).
wheel_frequency:
  - {section: "4.4", speed_kmh: 60.0, hz: 6.0, precision_hz: 0.5,
     wording: "Force due to mass-unbalance is modeled by a deterministic function with a single frequency component occurring at tire angular frequency of 6 Hz"}
  - {section: "4.5", speed_kmh: 50.0, hz: 4.5, precision_hz: 0.05,
     wording: "when vehicle speed was near 50 km/h (tire rolling frequency near 4.5 Hz)"}
  - {section: "4.5", speed_kmh: 62.0, hz: 6.0, precision_hz: 0.5,
     wording: "at 6 Hz over other segments when vehicle speed was near 62 km/h (tire rolling frequency near 6 Hz)"}
  - {section: "5.3.1", speed_kmh: 45.0, hz: 4.5, precision_hz: 0.05,
     wording: "at 45 km/hr, tire angular speed is near 4.5 Hz which corresponds to the resonant frequency of bogie pitch mode"}
  - {section: "6.3 bullet 4", speed_kmh: 45.0, hz: 4.2, precision_hz: 0.05,
     wording: "At 45 and 75 km/h the tire angular speed corresponds to 4.2 and 7.2 Hz, respectively"}
  - {section: "6.3 bullet 4", speed_kmh: 75.0, hz: 7.2, precision_hz: 0.05,
     wording: "At 45 and 75 km/h the tire angular speed corresponds to 4.2 and 7.2 Hz, respectively"}

# ------------------------------------------------------------------------- secs. 5.3.1, 5.3.2
# Operating parameters (Figs. 5.1, 5.2): speed 45 / 60 / 75 km/h at 100 % load, load 0 / 50 /
# 100 % at 60 km/h. The text gives no rms values, only orderings. Claims:
#   higher: [a, b]     the rms at level a exceeds the rms at level b;
#   decreasing / increasing: the rms falls / rises from each listed level to the next;
#   small: every listed level is within 5 % of the last one.
# Levels are km/h for speed and % for load.
operating:
  - section: "5.3.1"
    figure: "5.1(a)"
    group: speed
    wording: "Figure 5.1 (a) illustrates effect of vehicle speed on the overall rms acceleration at operator level in vertical, roll and pitch directions. With increasing speed overall rms acceleration must also increase due to increase in unbalance force."
    reading: "the overall rms of each axis the figure shows (vertical, roll, pitch) rises from 45 to 60 to 75 km/h"
    alternative: "an expectation about the unbalance part alone (its force grows with v²), not a reading of the figure: the same paragraph has the vertical rms at 45 km/h above that at 60 km/h and the roll rms falling with speed"
    claims:
      - {axes: [vertical, roll, pitch], measures: [overall], claim: increasing, levels: [45, 60, 75]}
  - section: "5.3.1"
    figure: "5.1(a)"
    group: speed
    wording: "Vertical rms acceleration at 45 km/h is more than that at 60 km/h due to the fact that at 45 km/hr, tire angular speed is near 4.5 Hz which corresponds to the resonant frequency of bogie pitch mode."
    claims:
      - {axes: [vertical], measures: [overall], claim: higher, levels: [45, 60]}
  - section: "5.3.1"
    figure: "5.1(a)"
    group: speed
    wording: "Roll rms acceleration decreases with increasing speed while pitch rms acceleration increases."
    claims:
      - {axes: [roll], measures: [overall], claim: decreasing, levels: [45, 60, 75]}
      - {axes: [pitch], measures: [overall], claim: increasing, levels: [45, 60, 75]}
  - section: "5.3.1"
    figure: "5.1(b)"
    group: speed
    wording: "Figure 5.1 (b) illustrates effect of speed on weighted rms acceleration; here magnitude of acceleration at 75 km/h is more due to weightings used which enhance the magnitude in 4-8 Hz frequency range."
    reading: "the vertical weighted rms at 75 km/h exceeds that at 60 km/h"
    alternative: "it is the largest of the three speeds (75 > 45 as well); the sentence names neither the axis nor what 75 km/h is compared with"
    claims:
      - {axes: [vertical], measures: [weighted], claim: higher, levels: [75, 60]}
  - section: "5.3.1"
    figure: "5.1(c)"
    group: speed
    wording: "Vertical response shows same trend as in overall rms acceleration while roll response shows opposite trend of what is shown in Fig. 5.1(a). This is due to the fact that although responses in 4.5-7 Hz frequency range increases with speed, the overall response decreases due to decrease in response at other frequency components."
    claims:
      - {axes: [vertical], measures: [band], claim: higher, levels: [45, 60]}
      - {axes: [roll], measures: [band], claim: increasing, levels: [45, 60, 75]}
  - section: "6.3 bullet 4"
    figure: "5.1"
    group: speed
    wording: "The magnitude of vertical rms acceleration at 45 and 75 km/h was higher when compared to that at 60 km/h."
    reading: "overall (unweighted) vertical rms, as in sec. 5.3.1's Fig. 5.1(a)"
    claims:
      - {axes: [vertical], measures: [overall], claim: higher, levels: [45, 60]}
      - {axes: [vertical], measures: [overall], claim: higher, levels: [75, 60]}
  - section: "6.3 bullet 4"
    figure: "5.1"
    group: speed
    wording: "Alternately, it could be concluded that the ride quality of the metro car can be enhanced at speeds which do not correspond to the resonant frequencies of the rigid body modes i.e. 45 km/h and 65~70 km/h."
    reading: "the weighted vertical rms at 65 and 70 km/h is below that at 60 and at 75 km/h (the 45 km/h of the same sentence contradicts the bullet's first half, which finds 45 km/h worse than 60 km/h, and is not compared)"
    claims:
      - {axes: [vertical], measures: [weighted], claim: higher, levels: [60, 65]}
      - {axes: [vertical], measures: [weighted], claim: higher, levels: [60, 70]}
      - {axes: [vertical], measures: [weighted], claim: higher, levels: [75, 65]}
      - {axes: [vertical], measures: [weighted], claim: higher, levels: [75, 70]}
  - section: "5.3.2"
    figure: "5.2"
    group: load
    wording: "As stated, with increasing load natural frequency of car vertical mode decreases and due to decreasing acceleration magnitude of the track roughness PSD below 3Hz, response also starts decreasing. Same trend is evident in weighted and band rms acceleration."
    claims:
      - {axes: [vertical], measures: [overall, weighted, band], claim: decreasing, levels: [0, 50, 100]}
  - section: "5.3.2"
    figure: "5.2"
    group: load
    wording: "Roll and pitch responses of the car body have little effect due to change in loading conditions, as evident from similar magnitude of overall, weighted and band rms accelerations."
    claims:
      - {axes: [roll, pitch], measures: [overall, weighted, band], claim: small, levels: [0, 50, 100]}
  - section: "6.3 bullet 5"
    figure: "5.2"
    group: load
    wording: "It was observed that the magnitude of rms acceleration in the vertical direction was minimum when the passenger load was maximum due to change in resonant frequencies of the car vertical mode."
    claims:
      - {axes: [vertical], measures: [overall], claim: higher, levels: [0, 100]}
      - {axes: [vertical], measures: [overall], claim: higher, levels: [50, 100]}

# The load model behind sec. 5.3.2: Table 4.1's car body mass and the rated load (sec. 3.2: "The
# cars used in both the models had identical passenger capacity of 160 passengers"). The thesis
# does not say which load Table 4.1 holds; the passenger mass per person is ours (75 kg).
load_model:
  car_body_mass_kg: 16960.0
  car_body_mass_section: "Table 4.1"
  passengers: 160
  passengers_section: "3.2"
  wording: "The loading conditions are varied from the operational condition of full load (100%) to empty (0%) and half load (50%)."

# ------------------------------------------------------------------------- secs. 5.3.3-5.3.16
# Design parameters at 80 and 120 % of nominal (60 km/h, 100 % load), one statement per sentence
# of the text, expanded into one comparison per axis × measure × level.
design:
  - section: "5.3.3"
    figure: "5.3(a)"
    parameter: car_mass
    wording: "The overall rms acceleration illustrated in Fig. 5.3(a) suggests 37% increase in vertical unweighted rms acceleration due to 20% decrease in car mass, while 11% decrease due to 20% increase in car mass."
    claims:
      - {axes: [vertical], measures: [overall], levels: [80], claim: percent, value: 37.0}
      - {axes: [vertical], measures: [overall], levels: [120], claim: percent, value: -11.0}
  - section: "5.3.3"
    figure: "5.3(a)"
    parameter: car_mass
    wording: "Roll rms acceleration (unweighted) decreases to 26% and 6%, respectively, due to both 20% increase and 20% decrease of car mass from reference value, while pitch rms acceleration seems largely unaffected by changes in car mass."
    reading: "'decreases to 26 %' = decreases by 26 %, at 120 % (then 6 % at 80 %), in the sentence's order"
    alternative: "decreases to 26 % and 6 % of nominal (−74 % and −94 %)"
    claims:
      - {axes: [roll], measures: [overall], levels: [120], claim: percent, value: -26.0}
      - {axes: [roll], measures: [overall], levels: [80], claim: percent, value: -6.0}
      - {axes: [pitch], measures: [overall], levels: [80, 120], claim: small}
  - section: "5.3.3"
    figure: "5.3(b)"
    parameter: car_mass
    wording: "The weighted rms acceleration (Fig. 5.3(b)) reveals similar trends and magnitudes of vertical, roll and pitch rms accelerations as demonstrated by overall rms acceleration (Fig. 5.3(a))."
    reading: "the directions of the overall rms (no numbers are read from 'similar magnitudes')"
    claims:
      - {axes: [vertical], measures: [weighted], levels: [80], claim: increase}
      - {axes: [vertical], measures: [weighted], levels: [120], claim: decrease}
      - {axes: [roll], measures: [weighted], levels: [80, 120], claim: decrease}
      - {axes: [pitch], measures: [weighted], levels: [80, 120], claim: small}
  - section: "5.3.3"
    figure: "5.3(c)"
    parameter: car_mass
    wording: "Vertical and pitch accelerations reveal similar trend, while roll acceleration shows no change which could be attributed to the fact that car roll response occurs at frequencies below 3 Hz."
    reading: "band vertical follows the overall vertical's direction; 'similar trend' of pitch is not compared (similar to what is not said)"
    claims:
      - {axes: [vertical], measures: [band], levels: [80], claim: increase}
      - {axes: [vertical], measures: [band], levels: [120], claim: decrease}
      - {axes: [roll], measures: [band], levels: [80, 120], claim: small}

  - section: "5.3.4"
    figure: "5.4(a)"
    parameter: car_roll_inertia
    wording: "Although the vertical and pitch response mostly remain unaffected, the roll response decreases with either increase or decrease in car roll inertia. Overall roll rms acceleration (Fig. 5.4(a)) decreases to 33% and 35% due to 20% decrease and 20% increase in car roll inertia, respectively."
    reading: "'decreases to 33 %' = decreases by 33 %"
    alternative: "decreases to 33 % and 35 % of nominal (−67 % and −65 %)"
    claims:
      - {axes: [vertical, pitch], measures: [overall], levels: [80, 120], claim: small}
      - {axes: [roll], measures: [overall], levels: [80], claim: percent, value: -33.0}
      - {axes: [roll], measures: [overall], levels: [120], claim: percent, value: -35.0}
  - section: "5.3.4"
    figure: "5.4(b)"
    parameter: car_roll_inertia
    wording: "Weighted rms acceleration (Fig. 5.4(b)) reveals increase of up to 5% in magnitude of vertical rms acceleration due to either decrease or increase of 20% in car roll moment of inertia. Roll rms acceleration decreases to 36% due to 20% change in car roll moment of inertia."
    reading: "'decreases to 36 %' = decreases by 36 %, at both levels"
    alternative: "decreases to 36 % of nominal (−64 %)"
    claims:
      - {axes: [vertical], measures: [weighted], levels: [80, 120], claim: up_to, value: 5.0}
      - {axes: [roll], measures: [weighted], levels: [80, 120], claim: percent, value: -36.0}
  - section: "5.3.4"
    figure: "5.4(c)"
    parameter: car_roll_inertia
    wording: "Figures 5.4(c) shows very small change in vertical and pitch response, which suggests that car roll mass moment of inertia changes do not affect vertical and pitch responses in the frequency range of 4-8 Hz, but due to 20% increase there is a decrease of 16% in roll rms acceleration in frequency range of 4-7 Hz."
    reading: "the 4-7 Hz of the sentence is the 4-8 Hz band of Fig. 5.4(c)"
    claims:
      - {axes: [vertical, pitch], measures: [band], levels: [80, 120], claim: small}
      - {axes: [roll], measures: [band], levels: [120], claim: percent, value: -16.0}

  - section: "5.3.5"
    figure: "5.5(a, b)"
    parameter: car_pitch_inertia
    wording: "Vertical and pitch rms acceleration shows increase due to both increase and decrease in pitch inertia. Roll acceleration shows a decrease due to pitch inertia change and this decrease is more due to 80% of reference inertia."
    claims:
      - {axes: [vertical, pitch], measures: [overall, weighted], levels: [80, 120], claim: increase}
      - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: decrease}
      - {axes: [roll], measures: [overall, weighted], levels: [80], claim: larger_than, direction: decrease, other_level: 120}
  - section: "5.3.5"
    figure: "5.5(c)"
    parameter: car_pitch_inertia
    wording: "In the frequency range of 4-8 Hz as shown in Fig. 5.5(c) decrease of up to 3% in vertical and 11.6% in pitch acceleration due to 20% increase in car pitch inertia."
    reading: "'up to' bounds the vertical 3 % only; the pitch change is 11.6 %"
    claims:
      - {axes: [vertical], measures: [band], levels: [120], claim: up_to, value: -3.0}
      - {axes: [pitch], measures: [band], levels: [120], claim: percent, value: -11.6}

  - section: "5.3.6"
    figure: "5.6(a, b)"
    parameter: spring_stiffness
    wording: "Figs. 5.6(a) and 5.6(b) show a similar percentage increase of 16.7% due to 20% increase in spring stiffness and decrease of 11.6% and 12% due to decrease of 20% in stiffness in vertical acceleration. Roll acceleration decreases due to change in stiffness from reference value."
    reading: "11.6 % overall (Fig. 5.6(a)) and 12 % weighted (Fig. 5.6(b)), in the figures' order"
    claims:
      - {axes: [vertical], measures: [overall, weighted], levels: [120], claim: percent, value: 16.7}
      - {axes: [vertical], measures: [overall], levels: [80], claim: percent, value: -11.6}
      - {axes: [vertical], measures: [weighted], levels: [80], claim: percent, value: -12.0}
      - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: decrease}
  - section: "5.3.6"
    figure: "5.6(c)"
    parameter: spring_stiffness
    wording: "Fig. 5.6(c) illustrates band rms acceleration, and here vertical acceleration decreases even due to increase in stiffness which implies that although overall effect of 20% stiffness increase is an increase in vertical response but in frequency band of 4-8 Hz there is a decrease in vertical acceleration and increase in roll acceleration. Also pitch rms acceleration shows more change in the range 4-7 Hz as compared to overall change as shown in Fig 5.6(a, b)."
    claims:
      - {axes: [vertical], measures: [band], levels: [120], claim: decrease}
      - {axes: [roll], measures: [band], levels: [120], claim: increase}
      - {axes: [pitch], measures: [band], levels: [80, 120], claim: larger_than, direction: either, other_measure: overall}

  - section: "5.3.7"
    figure: "5.7(a, b, c)"
    parameter: spring_damping
    wording: "Figs. 5.7(a), 5.7(b) and 5.7(c) show similar trend in all three responses. Due to 20% increase in damping there is decrease in magnitudes of responses. This decrease is more prominent in roll acceleration as compared to vertical and pitch acceleration."
    claims:
      - {axes: [vertical, roll, pitch], measures: [overall, weighted, band], levels: [120], claim: decrease}
      - {axes: [roll], measures: [overall, weighted, band], levels: [120], claim: larger_than, direction: decrease, other_axis: vertical}
      - {axes: [roll], measures: [overall, weighted, band], levels: [120], claim: larger_than, direction: decrease, other_axis: pitch}

  - section: "5.3.8"
    figure: "5.8(a, b)"
    parameter: bogie_mass
    wording: "Roll and pitch acceleration show similar respective trends in figure 5.8(a and b), where roll acceleration decrease due to change of bogie mass from reference value and decrease in magnitude is more at 80% of reference value. Pitch overall and weighted acceleration increases due to increase in bogie mass. Overall vertical acceleration increases due to decrease in reference value and vice-versa for increase in bogie mass."
    claims:
      - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: decrease}
      - {axes: [roll], measures: [overall, weighted], levels: [80], claim: larger_than, direction: decrease, other_level: 120}
      - {axes: [pitch], measures: [overall, weighted], levels: [120], claim: increase}
      - {axes: [vertical], measures: [overall], levels: [80], claim: increase}
      - {axes: [vertical], measures: [overall], levels: [120], claim: decrease}
  - section: "5.3.8"
    figure: "5.8(c)"
    parameter: bogie_mass
    wording: "Figure 5.8(c) shows different trend in vertical direction which could be attributed to the fact that due to 20% increase in bogie mass, bogie vertical mode natural frequency becomes same as tire rolling frequency (near 6 Hz) and therefore vertical acceleration increases in the frequency range of 4-8 Hz."
    claims:
      - {axes: [vertical], measures: [band], levels: [120], claim: increase}

  - section: "5.3.9"
    figure: "5.9(a, b, c)"
    parameter: bogie_roll_inertia
    wording: "As seen in Fig. 5.9(a, b and c) bogie roll has little or no affect on vertical or pitch rms accelerations. Overall and weighted rms roll acceleration decrease due to change in bogie roll inertia from reference value, while the rms acceleration value decreases more due to decrease in bogie roll moment inertia as compared to inertia increase. This is due to the fact that although due to inertia increase there is an overall decrease in rms acceleration value but band rms acceleration increases."
    claims:
      - {axes: [vertical, pitch], measures: [overall, weighted, band], levels: [80, 120], claim: small}
      - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: decrease}
      - {axes: [roll], measures: [overall, weighted], levels: [80], claim: larger_than, direction: decrease, other_level: 120}
      - {axes: [roll], measures: [band], levels: [120], claim: increase}

  - section: "5.3.10"
    figure: "5.10(a, b)"
    parameter: bogie_pitch_inertia
    wording: "Overall rms acceleration in vertical and pitch direction show little change due to change in bogie pitch inertia. Only roll acceleration shows an increase of 4.3% due to 20% increase in inertia. Although overall vertical acceleration shows small decrease, the weighted vertical rms acceleration shows an increase of more than 5% due to 20% change in bogie pitch inertia, which shows that bogie pitch effects are more prominent in 4-8 Hz."
    reading: "'small decrease' of the overall vertical at both levels; 'more than 5 %' weighted vertical at both levels (a '20 % change')"
    claims:
      - {axes: [vertical, pitch], measures: [overall], levels: [80, 120], claim: small}
      - {axes: [vertical], measures: [overall], levels: [80, 120], claim: decrease}
      - {axes: [roll], measures: [overall], levels: [120], claim: percent, value: 4.3}
      - {axes: [vertical], measures: [weighted], levels: [80, 120], claim: more_than, value: 5.0}

  - section: "5.3.11"
    figure: "5.11(a, b, c)"
    parameter: rubber_mount_stiffness
    wording: "While overall rms vertical acceleration increases with increase in rubber mount stiffness, there is a decreasing trend observed in weighted and band rms vertical accelerations. [...] Overall and weighted rms roll accelerations decrease due to change in rubber mount stiffness from reference value and this decrease is more than 10% due to 20% decrease in stiffness."
    claims:
      - {axes: [vertical], measures: [overall], levels: [120], claim: increase}
      - {axes: [vertical], measures: [overall], levels: [80], claim: decrease}
      - {axes: [vertical], measures: [weighted, band], levels: [120], claim: decrease}
      - {axes: [vertical], measures: [weighted, band], levels: [80], claim: increase}
      - {axes: [roll], measures: [overall, weighted], levels: [120], claim: decrease}
      - {axes: [roll], measures: [overall, weighted], levels: [80], claim: more_than, value: -10.0}

  - section: "5.3.12"
    figure: "5.12(a, b, c)"
    parameter: rubber_mount_damping
    wording: "Vertical rms acceleration in Figs. 5.12(a and c) show very little or no change while weighted rms vertical acceleration shows increase in magnitude with changes in damping. [...] Rubber mount damping affects roll acceleration the most as there is a decrease of 25% and 30%, respectively, in overall and weighted rms roll accelerations."
    reading: "the level of the roll decrease is not stated; sec. 6.3 bullet 9 says roll falls 'with either increase or decrease', so both levels are compared"
    alternative: "the decrease belongs to one level only (the text does not say which)"
    claims:
      - {axes: [vertical], measures: [overall, band], levels: [80, 120], claim: small}
      - {axes: [vertical], measures: [weighted], levels: [80, 120], claim: increase}
      - {axes: [roll], measures: [overall], levels: [80, 120], claim: percent, value: -25.0}
      - {axes: [roll], measures: [weighted], levels: [80, 120], claim: percent, value: -30.0}

  - section: "5.3.13"
    figure: "5.13(a, b, c)"
    parameter: axle_mass
    wording: "Overall rms acceleration illustrated in Fig. 5.13(a) shows very small decrease in vertical acceleration [...] Figures 5.13(b and c) illustrate weighted and band rms acceleration; these figures show an increase in vertical rms acceleration as they focus in the frequency range of 4-8 Hz. Roll and pitch accelerations in Fig. 5.13(a and b) show increase due to increase in axle mass and decrease due to 20% decrease in axle mass."
    reading: "the vertical statements describe the 120 % level ('due to increase in axle mass' in the sentence before)"
    claims:
      - {axes: [vertical], measures: [overall], levels: [120], claim: decrease}
      - {axes: [vertical], measures: [weighted, band], levels: [120], claim: increase}
      - {axes: [roll, pitch], measures: [overall, weighted], levels: [120], claim: increase}
      - {axes: [roll, pitch], measures: [overall, weighted], levels: [80], claim: decrease}

  - section: "5.3.14"
    figure: "5.14(a, b, c)"
    parameter: axle_roll_inertia
    wording: "There is very little change in vertical and pitch responses due to change in axle roll inertia. [...] Figures 5.14(a and c) show almost no change in rms acceleration while Fig. 5.14(b) reveals an increase of up to 5% in vertical weighted rms acceleration due to change in roll inertia. Roll rms acceleration as shown in Fig. 5.14(a and b) decrease due to change in axle roll inertia but in the frequency range of 4-8 Hz there is a decrease of 6% due to 20% decrease in inertia and increase of 6% rms acceleration due to 20% increase in inertia."
    claims:
      - {axes: [vertical, pitch], measures: [overall, band], levels: [80, 120], claim: small}
      - {axes: [vertical], measures: [weighted], levels: [80, 120], claim: up_to, value: 5.0}
      - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: decrease}
      - {axes: [roll], measures: [band], levels: [80], claim: percent, value: -6.0}
      - {axes: [roll], measures: [band], levels: [120], claim: percent, value: 6.0}

  - section: "5.3.15"
    figure: "5.15(a, b, c)"
    parameter: tyre_stiffness
    wording: "Vertical, roll and pitch rms acceleration (overall and weighted) show increase in magnitude with 20% increase in tire stiffness and vice-versa due to 20% decrease. Overall and weighted pitch rms acceleration increases due to 20% change in tire stiffness but the band rms acceleration shows decrease of 17% due to 20% decrease in tire stiffness which implies that although overall there is an increase in pitch acceleration magnitude due to decrease in tire stiffness, but in the frequency range of 4-8 Hz the magnitude of pitch acceleration decreases."
    reading: "pitch (overall and weighted) increases at both levels, as the second sentence says twice; vertical and roll follow the first sentence"
    alternative: "pitch falls at 80 % as the first sentence's 'vice-versa' says"
    claims:
      - {axes: [vertical, roll], measures: [overall, weighted], levels: [120], claim: increase}
      - {axes: [vertical, roll], measures: [overall, weighted], levels: [80], claim: decrease}
      - {axes: [pitch], measures: [overall, weighted], levels: [80, 120], claim: increase}
      - {axes: [pitch], measures: [band], levels: [80], claim: percent, value: -17.0}

  - section: "5.3.16"
    figure: "5.16(a, b, c)"
    parameter: tyre_damping
    wording: "Tire damping has minimal effect on overall vertical and pitch rms acceleration as seen from Fig. 5.16(a), while the overall roll rms acceleration decreases due to change in tire damping value from its nominal value. The overall rms acceleration decreases to 17.5% and 15% due to 20% decrease and increase, respectively, in the nominal value of the tire damping. Weighted rms acceleration in vertical direction increases up to 5% due to change in tire damping as shown in Fig. 5.16(b), suggesting increase in car vertical response in the 1-4 Hz range."
    reading: "'decreases to 17.5 %' = the overall roll rms decreases by 17.5 %"
    alternative: "decreases to 17.5 % and 15 % of nominal (−82.5 % and −85 %)"
    claims:
      - {axes: [vertical, pitch], measures: [overall], levels: [80, 120], claim: small}
      - {axes: [roll], measures: [overall], levels: [80], claim: percent, value: -17.5}
      - {axes: [roll], measures: [overall], levels: [120], claim: percent, value: -15.0}
      - {axes: [vertical], measures: [weighted], levels: [80, 120], claim: up_to, value: 5.0}
  - section: "5.3.16"
    figure: "5.16(c)"
    parameter: tyre_damping
    wording: "The band rms acceleration (Fig 5.16 (c)) reveals a small decrease in vertical rms acceleration due to 20% in tire damping, while the band roll rms acceleration decreases up to 2% due to 20% decrease in tire damping, suggesting very small influence of tire damping in the 4-8 Hz frequency range."
    reading: "the missing word is 'increase' (the small vertical decrease at 120 %), as sec. 6.3 bullet 10 says less damping raises the 4-8 Hz vertical rms"
    alternative: "a decrease at 80 %"
    claims:
      - {axes: [vertical], measures: [band], levels: [120], claim: decrease}
      - {axes: [roll], measures: [band], levels: [80], claim: up_to, value: -2.0}

# ------------------------------------------------------------------------------------ sec. 5.4
# The optimal set: per parameter one of 80 / 100 / 120 %, "The configuration which resulted in
# maximum decrease in overall, weighted and band rms acceleration". The text does not list the
# levels chosen (Fig. 5.17 shows only the reductions); sec. 6.3's recommendations below are the
# directions to compare the set with. `restated`: the same bar of Fig. 5.17 quoted again elsewhere
# with another number; the largest such gap is the thesis's reading precision of its percentages
# (src/verdict/, `Precision`).
optimal_set:
  section: "5.4, Fig. 5.17; 6.3 bullet 11"
  wording: "one configuration is chosen from a set of three configurations (80% of reference value, reference value and 120% of reference value) for each design parameter. The configuration which resulted in maximum decrease in overall, weighted and band rms acceleration, is chosen as an optimal design parameter."
  reductions:
    - {axis: vertical, measure: overall, percent: 12.1, section: "5.4, Fig. 5.17(a)",
       wording: "Vertical rms acceleration decreases by 12.1%",
       restated: {percent: 11.0, section: "6.3 bullet 11",
                  wording: "lower values of unweighted and weighted (vertical: 11%, roll: 50%, pitch: 14%) rms acceleration can be obtained"}}
    - {axis: roll, measure: overall, percent: 50.0, section: "5.4, Fig. 5.17(a)",
       wording: "while the roll and pitch unweighted rms accelerations decrease by 50% and 14.5%, respectively"}
    - {axis: pitch, measure: overall, percent: 14.5, section: "5.4, Fig. 5.17(a)",
       wording: "while the roll and pitch unweighted rms accelerations decrease by 50% and 14.5%, respectively",
       restated: {percent: 14.0, section: "6.3 bullet 11",
                  wording: "lower values of unweighted and weighted (vertical: 11%, roll: 50%, pitch: 14%) rms acceleration can be obtained"}}
    - {axis: vertical, measure: weighted, percent: 11.0, section: "6.3 bullet 11 (Fig. 5.17(b))",
       wording: "lower values of unweighted and weighted (vertical: 11%, roll: 50%, pitch: 14%) rms acceleration can be obtained",
       alternative: "sec. 5.4 says only 'similar decrease' to the overall 12.1 %"}
    - {axis: roll, measure: weighted, percent: 50.0, section: "6.3 bullet 11 (Fig. 5.17(b))",
       wording: "lower values of unweighted and weighted (vertical: 11%, roll: 50%, pitch: 14%) rms acceleration can be obtained"}
    - {axis: pitch, measure: weighted, percent: 14.0, section: "6.3 bullet 11 (Fig. 5.17(b))",
       wording: "lower values of unweighted and weighted (vertical: 11%, roll: 50%, pitch: 14%) rms acceleration can be obtained"}
    - {axis: vertical, measure: band, percent: 27.0, section: "6.3 bullet 11 (Fig. 5.17(c))",
       wording: "The optimal parameters result in decreasing the vertical, roll and pitch acceleration by 27%, 30% and 9.6%, respectively, in the 4-8 Hz frequency range."}
    - {axis: roll, measure: band, percent: 30.0, section: "6.3 bullet 11 (Fig. 5.17(c))",
       wording: "The optimal parameters result in decreasing the vertical, roll and pitch acceleration by 27%, 30% and 9.6%, respectively, in the 4-8 Hz frequency range."}
    - {axis: pitch, measure: band, percent: 9.6, section: "6.3 bullet 11 (Fig. 5.17(c))",
       wording: "The optimal parameters result in decreasing the vertical, roll and pitch acceleration by 27%, 30% and 9.6%, respectively, in the 4-8 Hz frequency range."}

# ------------------------------------------------------------------------------------ sec. 6.3
# The conclusions, by bullet, with the sections behind them. `summary` is the one-line form the
# study's summary table prints; `wording` the thesis's sentence(s).
#
# A bullet is judged only on rows about its own claim: its own `design` claims below (the
# bullet's sentence read as changes at 80 / 120 %, in the form of the design claims above), the
# rows of the other tables quoted from the bullet (section "6.3 bullet N": the speed orderings,
# tyre rolling and mode frequencies of bullet 4, the load orderings of bullet 5, the range of
# bullet 3, the recommended directions), and the tables named in `judged_by`
# (`measured_frequencies`: Table 4.3's measured column and the text's measured frequencies;
# `optimal_set`: the reductions of sec. 5.4 / Fig. 5.17).
conclusions:
  - id: coupling
    bullet: 1
    sections: "5.3.4, 5.3.5"
    summary: "Roll rms is affected by the car pitch inertia and pitch rms by the car roll inertia: a 3-D model is needed for the couplings."
    wording: "roll rms acceleration of the car is affected by changes in pitch mass moment of inertia of the car and similarly, pitch rms acceleration is affected by changes in roll mass moment of inertia, which suggests that a three dimensional mathematical model is necessary to understand the dynamic couplings involved in different planes."
    design:
      - parameter: car_pitch_inertia
        claims:
          - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: changes}
      - parameter: car_roll_inertia
        claims:
          - {axes: [pitch], measures: [overall, weighted], levels: [80, 120], claim: changes}
  - id: validation
    bullet: 2
    sections: "ch. 4"
    summary: "The model reproduces all major frequency components of the measured response."
    wording: "The ride dynamic mathematical model of the metro car developed in this dissertation was able to reproduce all the major frequency components in the frequency range of interest."
    judged_by: [measured_frequencies]
  - id: magnitude
    bullet: 3
    sections: "5.3.1, 5.3.2"
    summary: "The weighted vertical rms lies in 0.38-0.63 m/s²: a little to fairly uncomfortable (ISO 2631-1 Annex C)."
    wording: "The magnitude of weighted rms acceleration in the vertical direction for the metro car lies in the 0.38-0.63 m/s^2 range. [...] The weighted rms acceleration produced by the metro car lies in the little to fairly uncomfortable zone."
    range_m_per_s2: [0.38, 0.63]
    # Printed to 0.01 m/s².
    range_precision_m_per_s2: 0.005
    # The ISO 2631-1 Annex C ranges the bullet quotes.
    comfort_ranges:
      - {label: "a little uncomfortable", low_m_per_s2: 0.315, high_m_per_s2: 0.63}
      - {label: "fairly uncomfortable", low_m_per_s2: 0.5, high_m_per_s2: 1.0}
  - id: speed
    bullet: 4
    sections: "5.3.1"
    summary: "Vertical rms is higher at 45 and 75 km/h than at 60 km/h, because f_w (4.2, 7.2 Hz) meets the bogie pitch (4.5 Hz) and bounce (6.7 Hz) modes; ride is better away from those speeds."
    wording: "The magnitude of vertical rms acceleration at 45 and 75 km/h was higher when compared to that at 60 km/h. At 45 and 75 km/h the tire angular speed corresponds to 4.2 and 7.2 Hz, respectively, which is near the bogie pitch mode (4.5 Hz) and bogie bounce mode (6.7 Hz)."
  - id: load
    bullet: 5
    sections: "5.3.2, 5.3.3"
    summary: "Vertical rms is lowest at full load; more passenger load and car mass improve the ride."
    wording: "Thus, it could be concluded that increase in passenger load and car mass enhances the overall ride quality of the metro vehicle."
    design:
      - parameter: car_mass
        claims:
          - {axes: [vertical], measures: [overall, weighted], levels: [120], claim: decrease}
  - id: springs
    bullet: 6
    sections: "5.3.6, 5.3.7"
    summary: "Overall and weighted vertical rms decrease with softer and more damped elastomeric springs."
    wording: "Overall and weighted vertical ride rms acceleration decreases due to decrease in stiffness and increase in damping of the elastomeric springs. Therefore, the ride quality of the metro vehicle can be enhanced with a suspension system having softer springs and higher damping."
    design:
      - parameter: spring_stiffness
        claims:
          - {axes: [vertical], measures: [overall, weighted], levels: [80], claim: decrease}
      - parameter: spring_damping
        claims:
          - {axes: [vertical], measures: [overall, weighted], levels: [120], claim: decrease}
  - id: car_roll_inertia
    bullet: 7
    sections: "5.3.4"
    summary: "Changing the car roll inertia either way from nominal decreases the roll rms."
    wording: "Change in car roll mass moment of inertia from its nominal value decreases roll rms acceleration."
    design:
      - parameter: car_roll_inertia
        claims:
          - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: decrease}
  - id: unsprung_masses
    bullet: 8
    sections: "5.3.8, 5.3.13"
    summary: "Weighted vertical rms rises with either change of bogie and axle mass, but the 4-8 Hz band rms and the roll rms fall with 20 % lighter bogies and axles: lighter bogies and axles are better."
    wording: "The weighted rms acceleration in the vertical direction increases due to either increase or decrease in the nominal value of the bogie and axle mass. However, the rms acceleration in the 4-8 Hz frequency range decreases due to decrease in bogie and axle masses. The roll rms acceleration of the car also decreases due to 20% decrease in the masses of axle and bogie. It could thus be concluded that [...] lighter bogie and axles are required."
    design:
      - parameter: bogie_mass
        claims: &unsprung_mass
          - {axes: [vertical], measures: [weighted], levels: [80, 120], claim: increase}
          - {axes: [vertical], measures: [band], levels: [80], claim: decrease}
          - {axes: [roll], measures: [overall, weighted], levels: [80], claim: decrease}
      - parameter: axle_mass
        claims: *unsprung_mass
  - id: rubber_mounts
    bullet: 9
    sections: "5.3.11, 5.3.12"
    summary: "Weighted vertical rms is minimal at the nominal rubber-mount stiffness and damping; weighted roll rms falls with either change; stiffer, less damped mounts reduce roll at a small vertical cost."
    wording: "The weighted rms acceleration in the vertical direction are minimum at the nominal value of rubber mount stiffness and damping, while the weighted rms roll acceleration decreases significantly with either increase or decrease in the nominal value of rubber mount stiffness and damping. Therefore, roll vibration of the metro car can be reduced with a suspension element with higher stiffness and lower damping, at a small cost of increasing the vertical response."
    design:
      - parameter: rubber_mount_stiffness
        claims: &rubber_mount
          - {axes: [vertical], measures: [weighted], levels: [80, 120], claim: increase}
          - {axes: [roll], measures: [weighted], levels: [80, 120], claim: decrease}
      - parameter: rubber_mount_damping
        claims: *rubber_mount
  - id: tyre_stiffness
    bullet: 10
    sections: "5.3.15"
    summary: "Softer tyres lower the overall and weighted vertical and roll rms."
    wording: "Due to decrease in tire stiffness the overall and weighted vertical and roll rms acceleration decreases, suggesting a better ride quality of the metro car by employing tires with stiffness values lower when compared to the existing tires."
    design:
      - parameter: tyre_stiffness
        claims:
          - {axes: [vertical, roll], measures: [overall, weighted], levels: [80], claim: decrease}
  - id: tyre_damping
    bullet: 10
    sections: "5.3.16"
    summary: "Tyre damping matters more for roll than for vertical; less tyre damping lowers roll but slightly raises the 4-8 Hz vertical rms."
    wording: "The effect of tire damping is more pronounced in roll rms acceleration as compared to the vertical rms acceleration of the car. It is observed that in order to decrease the roll vibration of the car the damping value of the tire should be decreased, while, decreased damping would result in slight increase in the vertical rms acceleration in the 4-8 Hz frequency range."
    design:
      - parameter: tyre_damping
        claims:
          - {axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: larger_than, direction: either, other_axis: vertical}
          - {axes: [roll], measures: [overall, weighted], levels: [80], claim: decrease}
          - {axes: [vertical], measures: [band], levels: [80], claim: increase}
  - id: optimal_set
    bullet: 11
    sections: "5.4, Fig. 5.17"
    summary: "The optimal ±20 % set lowers the overall and weighted rms by about 11 % vertical, 50 % roll, 14 % pitch, and the 4-8 Hz band rms by 27 %, 30 %, 9.6 %."
    wording: "By employing optimal set of parameters (varied in the range of ±20% of the nominal value) lower values of unweighted and weighted (vertical: 11%, roll: 50%, pitch: 14%) rms acceleration can be obtained in vertical, roll and pitch directions. The optimal parameters result in decreasing the vertical, roll and pitch acceleration by 27%, 30% and 9.6%, respectively, in the 4-8 Hz frequency range."
    judged_by: [optimal_set]

# The direction sec. 6.3 recommends for a design parameter (higher / lower than nominal, or
# away_from_nominal: either way), compared with the levels of our optimal set. Parameters without
# an entry have no recommendation (car pitch inertia, bogie roll and pitch inertia, axle roll
# inertia).
recommendations:
  - {parameter: car_mass, direction: higher, bullet: 5,
     wording: "increase in passenger load and car mass enhances the overall ride quality"}
  - {parameter: car_roll_inertia, direction: away_from_nominal, bullet: 7,
     wording: "Change in car roll mass moment of inertia from its nominal value decreases roll rms acceleration"}
  - {parameter: spring_stiffness, direction: lower, bullet: 6,
     wording: "the ride quality of the metro vehicle can be enhanced with a suspension system having softer springs"}
  - {parameter: spring_damping, direction: higher, bullet: 6,
     wording: "softer springs and higher damping"}
  - {parameter: bogie_mass, direction: lower, bullet: 8,
     wording: "lighter bogie and axles are required"}
  - {parameter: rubber_mount_stiffness, direction: higher, bullet: 9,
     wording: "roll vibration of the metro car can be reduced with a suspension element with higher stiffness and lower damping"}
  - {parameter: rubber_mount_damping, direction: lower, bullet: 9,
     wording: "roll vibration of the metro car can be reduced with a suspension element with higher stiffness and lower damping"}
  - {parameter: axle_mass, direction: lower, bullet: 8,
     wording: "lighter bogie and axles are required"}
  - {parameter: tyre_stiffness, direction: lower, bullet: 10,
     wording: "a better ride quality of the metro car by employing tires with stiffness values lower when compared to the existing tires"}
  - {parameter: tyre_damping, direction: lower, bullet: 10,
     wording: "in order to decrease the roll vibration of the car the damping value of the tire should be decreased"}

# Slips of the text that the comparisons above have to read around.
slips:
  - {section: "6.2", text: "band rms acceleration was found in the frequency range of 4-7 Hz", reading: "4-8 Hz, as secs. 5.2.3 and 5.3.x define it"}
  - {section: "5.3.2, Fig. 5.2", text: "($v = 60$ km/h, 100% load)", reading: "the caption of the load figure names 100 % load; the figure varies the load"}
  - {section: "5.2.2, eq. 5.11", text: "H_s(p) = |(1 + p/(Q5 ω5) + (p/ω5)²(ω5/ω6)²) / (1 + p/(Q5 ω6) + (p/ω6)²)|²", reading: "ISO 2631-1 does not square H_s; the thesis's own weighting is compared as a variant (analysis.weighting: thesis_eq_5_11: the ISO H_s squared). Appendix eq. A.4 prints H_s unsquared with (ω5/ω6)² in both numerator and denominator"}
  - {section: "5.2.2, eqs. 5.4-5.6", text: "∫ S(f) × W(f) df", reading: "a weighted mean square is ∫ |W(f)|² S(f) df (ISO 2631-1); the model squares |W|"}
