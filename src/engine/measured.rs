//! The node as a comfort meter: the floor IMU's samples through the meter, each window set
//! against the prediction for the operating points it spanned, as `RideMeasured`, with the
//! defect watch's state for the diagnostics.
//!
//! How it fits: the engine hands every `sensor_msgs/Imu` to [`MeasuredSide::on_imu`] and every
//! evaluation's report to [`MeasuredSide::on_report`]. Time is the IMU's own stamps: a report
//! holds from the last stamp seen when it came until the next report or the window's end, so
//! the prediction is weighted by the same clock the measurement is. A window closes at the
//! first accepted sample `measured_window_s` after its first one; the lines of the wheel
//! harmonics are set at each window's start from the latest wheel frequency (a Goertzel line
//! needs its frequency to hold over the window).

use crate::compare::{compare, Comparison, DefectWatch, PredictedWindow, WatchState};
use crate::evaluate::RideReport;
use crate::meter::en12299::LinearSample;
use crate::meter::filter::RATE_RANGE_HZ;
use crate::meter::stream::{Sample, StreamConfig};
use crate::meter::{
    AxisWindow, Meter, MeterConfig, MeterError, Pushed, Refusal, WindowReport, STABLE_SAMPLES,
};

use crate::engine::synthetic_imu::ABSENT_AXIS_VARIANCE;
use crate::msg::{Header, Imu, MeasuredAxis, RideMeasured};
use crate::node_config::settings::MeasuredSettings;

/// The meter, the prediction of the current window and the defect watch.
pub struct MeasuredSide {
    settings: MeasuredSettings,
    meter: Meter,
    predicted: PredictedWindow,
    watch: DefectWatch,
    /// The report in force, and the IMU stamp from which it holds.
    current: Option<(RideReport, Option<f64>)>,
    last_stamp_s: Option<f64>,
    window_start_s: Option<f64>,
    harmonics: Vec<u32>,
    /// Harmonics set while a window is open: its lines were chosen at its start, so they take
    /// effect from the next window on.
    next_harmonics: Option<Vec<u32>>,
    /// The latest window's comparison and watch state, for the diagnostics.
    latest: Option<(Comparison, WatchState)>,
}

impl MeasuredSide {
    /// A meter with the node's settings.
    pub fn new(settings: MeasuredSettings) -> Result<MeasuredSide, MeterError> {
        let config = MeterConfig {
            stream: StreamConfig {
                gap_limit_s: settings.gap_limit_s,
                ..StreamConfig::default()
            },
            ..MeterConfig::default()
        };
        Ok(MeasuredSide {
            meter: Meter::new(config)?,
            predicted: PredictedWindow::default(),
            watch: DefectWatch::new(settings.hold_s),
            current: None,
            last_stamp_s: None,
            window_start_s: None,
            harmonics: (1..=settings.harmonics).collect(),
            next_harmonics: None,
            latest: None,
            settings,
        })
    }

    /// New settings while the node runs: the margin and hold time from the window that closes
    /// next, the gap limit from the next sample, the harmonics from the next window on. The
    /// window length is a start-up parameter, so it comes back unchanged.
    pub fn set_settings(&mut self, settings: MeasuredSettings) -> Result<(), MeterError> {
        self.meter.set_gap_limit(settings.gap_limit_s)?;
        self.watch.set_hold(settings.hold_s);
        if settings.harmonics != self.settings.harmonics {
            self.next_harmonics = Some((1..=settings.harmonics).collect());
        }
        self.settings = settings;
        Ok(())
    }

    /// The latest window's comparison and the watch's state.
    pub fn latest(&self) -> Option<&(Comparison, WatchState)> {
        self.latest.as_ref()
    }

    /// The evaluation's report holds from now (the last IMU stamp) on.
    pub fn on_report(&mut self, report: &RideReport) {
        self.hold_until(self.last_stamp_s);
        self.current = Some((report.clone(), self.last_stamp_s));
    }

    /// Adds the report in force, from its start to `until_s`, to the window's prediction.
    fn hold_until(&mut self, until_s: Option<f64>) {
        if let Some((report, since)) = &mut self.current {
            match (*since, until_s) {
                (Some(from), Some(to)) => self.predicted.add(report, to - from),
                (None, _) => {}
                (Some(_), None) => return,
            }
            *since = until_s;
        }
    }

    /// One IMU message: what the meter did with it (for the engine's log), and the window's
    /// message when it closed the window.
    pub fn on_imu(&mut self, imu: &Imu, frame_id: &str) -> (Pushed, Option<RideMeasured>) {
        let sample = sample_of(imu);
        let outcome = self.meter.push(sample);
        if let Pushed::Dropped { .. } = outcome {
            return (outcome, None);
        }
        let t = sample.stamp_s;
        if self.last_stamp_s.is_none() {
            if let Some((_, since)) = &mut self.current {
                since.get_or_insert(t);
            }
        }
        self.last_stamp_s = Some(t);
        let start = *self.window_start_s.get_or_insert(t);
        if t - start < self.settings.window_s {
            return (outcome, None);
        }
        (outcome, Some(self.close_window(start, t, imu, frame_id)))
    }

    fn close_window(
        &mut self,
        start_s: f64,
        end_s: f64,
        imu: &Imu,
        frame_id: &str,
    ) -> RideMeasured {
        self.hold_until(Some(end_s));
        let window = self.meter.close_window();
        let predicted = self.predicted.take();
        let comparison = compare(
            &window,
            predicted.as_ref(),
            self.settings.margin,
            &self.harmonics,
        );
        let state = match (&window.point_total, &predicted) {
            (Some(_), Some(_)) => self.watch.update(start_s, end_s, comparison.above_bound()),
            _ => self.watch.update(start_s, end_s, false),
        };
        let wheel_frequency_hz = self.current.as_ref().map(|(r, _)| r.wheel_frequency_hz);
        if let Some(h) = self.next_harmonics.take() {
            self.harmonics = h;
            // No line of the old set may outlive it (an empty set is always accepted).
            let _ = self.meter.set_line_frequencies(&[]);
        }
        self.set_lines(wheel_frequency_hz);
        self.window_start_s = Some(end_s);
        let header = Header {
            stamp: imu.header.stamp,
            frame_id: frame_id.to_string(),
        };
        let moving = predicted.is_some_and(|p| p.point_total().worst_case > 0.0);
        let status = Status::of(&window, moving, state);
        let msg = message(header, &window, &comparison, status, wheel_frequency_hz);
        self.latest = Some((comparison, state));
        msg
    }

    fn set_lines(&mut self, wheel_frequency_hz: Option<f64>) {
        let Some(f_w) = wheel_frequency_hz.filter(|f| *f > 0.0 && f.is_finite()) else {
            return;
        };
        let freqs: Vec<f64> = self.harmonics.iter().map(|&k| f64::from(k) * f_w).collect();
        // Valid by construction (finite, positive); a refusal keeps the previous lines.
        let _ = self.meter.set_line_frequencies(&freqs);
    }
}

/// The meter's sample from an IMU message. `covariance[0] = −1` marks a whole vector as
/// absent (sensor_msgs/Imu); a diagonal variance of at least [`ABSENT_AXIS_VARIANCE`] marks one
/// axis (how our synthetic IMU sends the axes it lacks). NaN values pass: the meter drops and
/// counts them.
pub fn sample_of(imu: &Imu) -> Sample {
    let accel = &imu.linear_acceleration_covariance;
    let rates = &imu.angular_velocity_covariance;
    Sample {
        stamp_s: imu.header.stamp.to_nanos() as f64 * 1e-9,
        vertical_m_per_s2: known(accel, 2).then_some(imu.linear_acceleration.z),
        roll_rate_rad_per_s: known(rates, 0).then_some(imu.angular_velocity.x),
        pitch_rate_rad_per_s: known(rates, 1).then_some(imu.angular_velocity.y),
    }
}

/// The IMU's vertical specific force, roll rate and pitch rate in the model's axes, as the
/// order tracker takes them (NaN where absent by [`sample_of`]'s rule): REP 103's rate about
/// +y (y left) is nose-down, the model's φ nose-up, so the pitch rate is its negative. The
/// meter's [`sample_of`] keeps the message's sign (an rms does not see it).
pub fn model_channels(imu: &Imu) -> [f64; 3] {
    let s = sample_of(imu);
    [
        s.vertical_m_per_s2.unwrap_or(f64::NAN),
        s.roll_rate_rad_per_s.unwrap_or(f64::NAN),
        s.pitch_rate_rad_per_s.map_or(f64::NAN, |y| -y),
    ]
}

/// The EN 12299 meter's sample from an IMU message: the three linear accelerations (REP 103
/// body frame: x forward, y left, z up), absent by [`sample_of`]'s rule.
pub fn linear_sample_of(imu: &Imu) -> LinearSample {
    let accel = &imu.linear_acceleration_covariance;
    let a = &imu.linear_acceleration;
    LinearSample {
        stamp_s: imu.header.stamp.to_nanos() as f64 * 1e-9,
        longitudinal_m_per_s2: known(accel, 0).then_some(a.x),
        lateral_m_per_s2: known(accel, 1).then_some(a.y),
        vertical_m_per_s2: known(accel, 2).then_some(a.z),
    }
}

/// Axis `axis` of a covariance's vector is measured: not the whole vector marked absent
/// (element 0 = −1), nor this axis by its variance.
fn known(cov: &[f64; 9], axis: usize) -> bool {
    cov[0] != -1.0 && cov[4 * axis] < ABSENT_AXIS_VARIANCE
}

/// The window's status (RideMeasured's constants).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Status {
    Ok,
    NoData,
    /// No data because the meter refuses the IMU's rate (reported as no data).
    Refused(Refusal),
    NoPrediction,
    AboveBound {
        for_s: f64,
    },
    DefectSuspected {
        for_s: f64,
    },
}

impl Status {
    /// `predicted`: the window has a prediction that is not zero (the car moved).
    fn of(window: &WindowReport, predicted: bool, state: WatchState) -> Status {
        let end = window.last_stamp_s.unwrap_or(f64::NAN);
        match state {
            _ if window.point_total.is_none() => match window.refused {
                Some(refusal) => Status::Refused(refusal),
                None => Status::NoData,
            },
            _ if !predicted => Status::NoPrediction,
            WatchState::Within => Status::Ok,
            WatchState::Above { since_s } => Status::AboveBound {
                for_s: end - since_s,
            },
            WatchState::Alarm { since_s } => Status::DefectSuspected {
                for_s: end - since_s,
            },
        }
    }

    fn code(self) -> u8 {
        match self {
            Status::Ok => RideMeasured::STATUS_OK,
            Status::NoData | Status::Refused(_) => RideMeasured::STATUS_NO_DATA,
            Status::NoPrediction => RideMeasured::STATUS_NO_PREDICTION,
            Status::AboveBound { .. } => RideMeasured::STATUS_ABOVE_BOUND,
            Status::DefectSuspected { .. } => RideMeasured::STATUS_DEFECT_SUSPECTED,
        }
    }

    fn text(self, excess_harmonics: &[u32]) -> String {
        let harmonics = match excess_harmonics {
            [] => String::new(),
            ks => {
                let ks: Vec<String> = ks.iter().map(u32::to_string).collect();
                format!(
                    "; the excess is at k = {} x the wheel frequency",
                    ks.join(", ")
                )
            }
        };
        match self {
            Status::Ok => "measured within the predicted worst case".to_string(),
            Status::NoData => "no valid vertical IMU sample in the window".to_string(),
            Status::Refused(Refusal::Unsupported { rate_hz }) => format!(
                "no IMU sample measured in the window: the meter refuses the IMU's sample rate rate_hz = {rate_hz:.3} Hz (its range is {}-{} Hz, and its filters must hold their stated bound)",
                RATE_RANGE_HZ[0], RATE_RANGE_HZ[1]
            ),
            Status::Refused(Refusal::IntervalsAboveGapLimit {
                interval_s,
                gap_limit_s,
            }) => format!(
                "no IMU sample measured in the window: the IMU's stamps are {interval_s:.3} s apart, more than gap_limit_s = {gap_limit_s} s, so no rate can be learnt"
            ),
            Status::Refused(Refusal::Unstable { rate_hz }) => format!(
                "no IMU sample measured in the window: the IMU's sample rate wanders (latest {rate_hz:.3} Hz), refused until {STABLE_SAMPLES} intervals in a row are regular"
            ),
            Status::NoPrediction => {
                "no prediction to compare: no model evaluation during the window, or the car stood still".to_string()
            }
            Status::AboveBound { for_s } => {
                format!("measured above the predicted worst case for {for_s:.1} s{harmonics}")
            }
            Status::DefectSuspected { for_s } => format!(
                "measured above the predicted worst case for {for_s:.1} s: probable wheel or track defect{harmonics}"
            ),
        }
    }
}

fn or_nan(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

fn axis_message(w: &AxisWindow, c: &crate::compare::AxisComparison) -> MeasuredAxis {
    let m = w.metrics;
    MeasuredAxis {
        present: m.is_some(),
        sample_count: m.map_or(0, |m| u32::try_from(m.sample_count).unwrap_or(u32::MAX)),
        weighted_rms: or_nan(m.map(|m| m.weighted_rms)),
        mtvv: or_nan(m.map(|m| m.mtvv)),
        vdv: or_nan(m.map(|m| m.vdv)),
        msdv: or_nan(m.and_then(|m| m.msdv)),
        crest_factor: or_nan(m.and_then(|m| m.crest_factor)),
        mtvv_ratio: or_nan(m.and_then(|m| m.checks.mtvv_ratio)),
        vdv_ratio: or_nan(m.and_then(|m| m.checks.vdv_ratio)),
        additional_method_required: m.is_some_and(|m| m.checks.additional_method_required),
        predicted_weighted_rms: or_nan(c.predicted.map(|p| p.expected)),
        predicted_worst_case_weighted_rms: or_nan(c.predicted.map(|p| p.worst_case)),
        ratio: or_nan(c.ratio),
        above_bound: c.above_bound,
    }
}

fn message(
    header: Header,
    w: &WindowReport,
    c: &Comparison,
    status: Status,
    wheel_frequency_hz: Option<f64>,
) -> RideMeasured {
    let s = &w.stream;
    let count = |n: u64| u32::try_from(n).unwrap_or(u32::MAX);
    let duration = match (w.first_stamp_s, w.last_stamp_s) {
        (Some(a), Some(b)) => b - a,
        _ => f64::NAN,
    };
    let comfort = w.point_total.as_ref().map(|t| &t.comfort);
    RideMeasured {
        header,
        status: status.code(),
        status_text: status.text(&c.excess_harmonics),
        window_duration: duration,
        sample_count: count(s.accepted),
        sample_rate: or_nan(w.rate_hz),
        dropped_count: count(s.duplicates + s.out_of_order + s.non_finite_stamps),
        gap_count: count(s.gaps),
        rate_change_count: count(s.rate_changes),
        vertical: axis_message(&w.vertical, &c.vertical),
        roll: axis_message(&w.roll, &c.roll),
        pitch: axis_message(&w.pitch, &c.pitch),
        point_vibration_total_value: or_nan(c.point.measured),
        comfort_class: comfort.map_or(0, |a| a.class.code()),
        comfort_label: comfort.map_or(String::new(), |a| a.class.label().to_string()),
        predicted_point_vibration_total_value: or_nan(c.point.predicted.map(|p| p.expected)),
        predicted_worst_case_point_vibration_total_value: or_nan(
            c.point.predicted.map(|p| p.worst_case),
        ),
        point_ratio: or_nan(c.point.ratio),
        excess_harmonics: c.excess_harmonics.clone(),
        wheel_frequency: or_nan(wheel_frequency_hz),
    }
}
