//! The node's EN 12299 comfort: the floor IMU's three linear accelerations through
//! [`En12299Meter`], a `RideComfortEn12299` per continuous-comfort reading (every second of the
//! IMU's stamps), each carrying the latest completed zone's N_MV and the prediction at the
//! latest evaluation.
//!
//! How it fits: beside [`super::measured::MeasuredSide`] (the ISO 2631-1 windows), on the same
//! IMU messages and the same absent-axis rule ([`linear_sample_of`]). The engine hands every
//! `sensor_msgs/Imu` to [`En12299Side::on_imu`] and every evaluation's EN 12299 prediction to
//! [`En12299Side::on_prediction`]. Definitions: docs/en12299.md.

use ros2_client::builtin_interfaces::Time;

use crate::compare::en12299::{AxisPrediction, PredictedEn12299};
use crate::engine::measured::linear_sample_of;
use crate::evaluate::OperatingPoint;
use crate::meter::en12299::{ComfortScale, ContinuousComfort, En12299Meter, PerAxis, Zone};
use crate::meter::stream::StreamConfig;
use crate::meter::MeterError;
use crate::msg::{Header, Imu, RideComfortEn12299 as Msg};

/// The meter, its latest zone and the latest prediction.
pub struct En12299Side {
    meter: En12299Meter,
    zone: Option<Zone>,
    prediction: Option<PredictedEn12299>,
    /// The operating point of `prediction` (or of the failed attempt).
    predicted_op: Option<OperatingPoint>,
}

impl En12299Side {
    /// A meter with the node's IMU gap limit.
    pub fn new(gap_limit_s: f64) -> Result<En12299Side, MeterError> {
        let stream = StreamConfig {
            gap_limit_s,
            ..StreamConfig::default()
        };
        Ok(En12299Side {
            meter: En12299Meter::new(stream)?,
            zone: None,
            prediction: None,
            predicted_op: None,
        })
    }

    /// A new gap limit, from the next sample on.
    pub fn set_gap_limit(&mut self, gap_limit_s: f64) -> Result<(), MeterError> {
        self.meter.set_gap_limit(gap_limit_s)
    }

    /// The prediction at the latest evaluation's point `op` (None: it failed, so none is
    /// claimed).
    pub fn on_prediction(&mut self, op: OperatingPoint, prediction: Option<PredictedEn12299>) {
        self.prediction = prediction;
        self.predicted_op = Some(op);
    }

    /// Whether the prediction in force was made at `op` (and succeeded).
    pub fn predicted_at(&self, op: OperatingPoint) -> bool {
        self.prediction.is_some() && self.predicted_op == Some(op)
    }

    /// One IMU message: a message per reading it closed (none most of the time; more than one
    /// only after a stamp jump within the gap limit).
    pub fn on_imu(&mut self, imu: &Imu, frame_id: &str) -> Vec<Msg> {
        self.meter.push(linear_sample_of(imu));
        let report = self.meter.take_report();
        if report.continuous.is_empty() && report.zones.is_empty() {
            return Vec::new();
        }
        // A zone closes with the reading at its end (the meter pushes both in one step): each
        // reading carries the zones that closed at or before its stamp.
        let mut zones = report.zones.into_iter().peekable();
        let mut out = Vec::with_capacity(report.continuous.len());
        for reading in &report.continuous {
            while let Some(z) = zones.next_if(|z| z.end_stamp_s <= reading.end_stamp_s) {
                self.zone = Some(z);
            }
            out.push(self.message(reading, frame_id));
        }
        if let Some(z) = zones.last() {
            self.zone = Some(z);
        }
        out
    }

    fn message(&self, reading: &ContinuousComfort, frame_id: &str) -> Msg {
        let c = &reading.c_c_m_per_s2;
        let mut m = Msg {
            header: Header {
                stamp: time_of(reading.end_stamp_s),
                frame_id: frame_id.to_string(),
            },
            c_cx_present: c.longitudinal.is_some(),
            c_cx: or_nan(c.longitudinal),
            c_cy_present: c.lateral.is_some(),
            c_cy: or_nan(c.lateral),
            c_cz_present: c.vertical.is_some(),
            c_cz: or_nan(c.vertical),
            ..no_zone_nor_prediction()
        };
        if let Some(z) = &self.zone {
            set_zone(&mut m, z);
        }
        if let Some(p) = &self.prediction {
            set_prediction(&mut m, p);
        }
        m
    }
}

/// A message with no zone and no prediction: every value NaN, every flag and status "none".
fn no_zone_nor_prediction() -> Msg {
    Msg {
        header: Header::default(),
        c_cx_present: false,
        c_cx: f64::NAN,
        c_cy_present: false,
        c_cy: f64::NAN,
        c_cz_present: false,
        c_cz: f64::NAN,
        zone_status: Msg::ZONE_NONE_YET,
        zone_start: Time::ZERO,
        zone_end: Time::ZERO,
        a_xp95_present: false,
        a_xp95: f64::NAN,
        a_yp95_present: false,
        a_yp95: f64::NAN,
        a_zp95_present: false,
        a_zp95: f64::NAN,
        n_mv: f64::NAN,
        n_mv_scale: Msg::SCALE_NONE,
        n_mv_scale_words: String::new(),
        n_mv_lower_bound: f64::NAN,
        predicted_x_status: Msg::PREDICTION_NONE,
        predicted_y_status: Msg::PREDICTION_NONE,
        predicted_z_status: Msg::PREDICTION_NONE,
        predicted_c_cz: f64::NAN,
        predicted_a_zp95: f64::NAN,
    }
}

fn set_zone(m: &mut Msg, z: &Zone) {
    let p: &PerAxis = &z.p95_m_per_s2;
    m.zone_start = time_of(z.start_stamp_s);
    m.zone_end = time_of(z.end_stamp_s);
    m.a_xp95_present = p.longitudinal.is_some();
    m.a_xp95 = or_nan(p.longitudinal);
    m.a_yp95_present = p.lateral.is_some();
    m.a_yp95 = or_nan(p.lateral);
    m.a_zp95_present = p.vertical.is_some();
    m.a_zp95 = or_nan(p.vertical);
    match z.mean_comfort {
        Some(mc) => {
            m.zone_status = Msg::ZONE_N_MV;
            m.n_mv = mc.n_mv;
            m.n_mv_scale = scale_code(mc.scale);
            m.n_mv_scale_words = mc.scale.words().to_string();
        }
        None => {
            m.zone_status = Msg::ZONE_N_MV_NOT_GIVEN;
            m.n_mv_lower_bound = or_nan(z.n_mv_lower_bound);
        }
    }
}

fn set_prediction(m: &mut Msg, p: &PredictedEn12299) {
    let status = |a: &AxisPrediction| match a {
        AxisPrediction::Predicted(_) => Msg::PREDICTION_GIVEN,
        AxisPrediction::NotInModel { .. } => Msg::PREDICTION_NOT_IN_MODEL,
    };
    m.predicted_x_status = status(&p.longitudinal);
    m.predicted_y_status = status(&p.lateral);
    m.predicted_z_status = status(&p.vertical);
    if let AxisPrediction::Predicted(z) = &p.vertical {
        m.predicted_c_cz = z.rms_m_per_s2;
        m.predicted_a_zp95 = z.p95_m_per_s2;
    }
}

/// The message's constant of a scale.
pub fn scale_code(scale: ComfortScale) -> u8 {
    match scale {
        ComfortScale::VeryComfortable => Msg::SCALE_VERY_COMFORTABLE,
        ComfortScale::Comfortable => Msg::SCALE_COMFORTABLE,
        ComfortScale::Medium => Msg::SCALE_MEDIUM,
        ComfortScale::Uncomfortable => Msg::SCALE_UNCOMFORTABLE,
        ComfortScale::VeryUncomfortable => Msg::SCALE_VERY_UNCOMFORTABLE,
    }
}

/// A meter stamp (s, from the IMU's nanoseconds) back as a ROS time, to the f64 stamp's
/// resolution (about 0.2 µs at today's epoch). Saturating: `as` maps out-of-range to the
/// bounds, and the meter only holds finite stamps.
fn time_of(stamp_s: f64) -> Time {
    Time::from_nanos((stamp_s * 1e9).round() as i64)
}

fn or_nan(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}
