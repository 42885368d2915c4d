//! `replay --check` of the measured windows (`/ride/measured`): the bag's recorded IMU
//! messages, in the order the node received them, go through a fresh copy of the node's meter
//! ([`MeasuredSide`], the node's window, gap limit and margin), and each recorded window must
//! be the recomputed one in everything the IMU alone decides: stamp, duration, counts, rate,
//! and per axis presence, weighted rms, MTVV, VDV, MSDV, crest factor, the ISO 2631-1 6.3.3
//! ratios and verdict, the point vibration total value and its class. The prediction in a
//! window depends on when the live node's evaluations came relative to the IMU stamps, which a
//! recording does not fix (see the parent module), so the predicted fields are checked for
//! consistency with the rest of the message instead: each ratio is measured / predicted, each
//! `above_bound` is measured > (1 + margin) × predicted worst case, and the predicted point
//! totals are the point rule applied to the predicted axes.

use super::pairs::Pairs;
use super::{CheckReport, Compare};
use crate::comfort::point_vibration_total_value;
use crate::engine::measured::MeasuredSide;
use crate::meter::MeterError;
use crate::msg::{Imu, MeasuredAxis, RideMeasured};
use crate::node_config::settings::NodeSettings;

/// The meter run over the recorded IMU and the recorded windows, in bag order.
pub(super) struct MeasuredCheck {
    side: MeasuredSide,
    frame_id: String,
    margin: f64,
    pairs: Pairs<RideMeasured>,
}

impl MeasuredCheck {
    pub(super) fn new(settings: &NodeSettings) -> Result<MeasuredCheck, MeterError> {
        Ok(MeasuredCheck {
            side: MeasuredSide::new(settings.measured)?,
            frame_id: settings.frame_id.clone(),
            margin: settings.measured.margin,
            pairs: Pairs::new(),
        })
    }

    /// One recorded IMU message.
    pub(super) fn imu(&mut self, imu: &Imu) {
        let (_, window) = self.side.on_imu(imu, &self.frame_id);
        self.pairs.imu(window);
    }

    /// One recorded window, logged at `log_time_ns`.
    pub(super) fn window(&mut self, log_time_ns: u64, msg: RideMeasured) {
        self.pairs.recorded_at(log_time_ns, msg);
    }

    /// Recorded windows so far.
    pub(super) fn recorded(&self) -> usize {
        self.pairs.recorded()
    }

    /// Compares every recorded window (on `topic`) into `report`.
    pub(super) fn finish(
        &self,
        report: &mut CheckReport,
        tolerance: f64,
        keep: usize,
        topic: &str,
    ) {
        self.pairs
            .finish(report, tolerance, keep, topic, "window", |c, rec, want| {
                consistent(c, rec, self.margin);
                if let Some(want) = want {
                    same_measurement(c, rec, want);
                }
            });
    }
}

/// The fields the IMU alone decides.
fn same_measurement(c: &mut Compare<'_>, rec: &RideMeasured, want: &RideMeasured) {
    c.text(
        "header.stamp",
        rec.header.stamp.to_nanos().to_string(),
        want.header.stamp.to_nanos().to_string(),
    );
    c.num("window_duration", rec.window_duration, want.window_duration);
    c.num("sample_rate", rec.sample_rate, want.sample_rate);
    for (f, a, b) in [
        ("sample_count", rec.sample_count, want.sample_count),
        ("dropped_count", rec.dropped_count, want.dropped_count),
        ("gap_count", rec.gap_count, want.gap_count),
        (
            "rate_change_count",
            rec.rate_change_count,
            want.rate_change_count,
        ),
    ] {
        c.text(f, a.to_string(), b.to_string());
    }
    for (name, a, b) in [
        ("vertical", &rec.vertical, &want.vertical),
        ("roll", &rec.roll, &want.roll),
        ("pitch", &rec.pitch, &want.pitch),
    ] {
        same_axis(c, name, a, b);
    }
    c.num(
        "point_vibration_total_value",
        rec.point_vibration_total_value,
        want.point_vibration_total_value,
    );
    c.text(
        "comfort_class",
        rec.comfort_class.to_string(),
        want.comfort_class.to_string(),
    );
    c.text(
        "comfort_label",
        rec.comfort_label.clone(),
        want.comfort_label.clone(),
    );
}

fn same_axis(c: &mut Compare<'_>, name: &str, a: &MeasuredAxis, b: &MeasuredAxis) {
    c.text(
        &format!("{name}.present"),
        a.present.to_string(),
        b.present.to_string(),
    );
    c.text(
        &format!("{name}.sample_count"),
        a.sample_count.to_string(),
        b.sample_count.to_string(),
    );
    for (f, x, y) in [
        ("weighted_rms", a.weighted_rms, b.weighted_rms),
        ("mtvv", a.mtvv, b.mtvv),
        ("vdv", a.vdv, b.vdv),
        ("msdv", a.msdv, b.msdv),
        ("crest_factor", a.crest_factor, b.crest_factor),
        ("mtvv_ratio", a.mtvv_ratio, b.mtvv_ratio),
        ("vdv_ratio", a.vdv_ratio, b.vdv_ratio),
    ] {
        c.num(&format!("{name}.{f}"), x, y);
    }
    c.text(
        &format!("{name}.additional_method_required"),
        a.additional_method_required.to_string(),
        b.additional_method_required.to_string(),
    );
}

/// measured / predicted, NaN without a (non-zero) prediction, as the node forms it.
fn ratio(measured: f64, predicted: f64) -> f64 {
    if predicted > 0.0 {
        measured / predicted
    } else {
        f64::NAN
    }
}

/// Above (1 + margin) × the worst case, never against a zero or missing one.
fn above(measured: f64, worst_case: f64, margin: f64) -> bool {
    worst_case > 0.0 && measured > worst_case * (1.0 + margin)
}

/// The predicted fields against the rest of the message.
fn consistent(c: &mut Compare<'_>, rec: &RideMeasured, margin: f64) {
    for (name, a) in [
        ("vertical", &rec.vertical),
        ("roll", &rec.roll),
        ("pitch", &rec.pitch),
    ] {
        let want = ratio(a.weighted_rms, a.predicted_weighted_rms);
        c.num(&format!("{name}.ratio"), a.ratio, want);
        let bound = above(a.weighted_rms, a.predicted_worst_case_weighted_rms, margin);
        c.text(
            &format!("{name}.above_bound"),
            a.above_bound.to_string(),
            bound.to_string(),
        );
    }
    let total = |f: fn(&MeasuredAxis) -> f64| {
        point_vibration_total_value(f(&rec.vertical), f(&rec.roll), f(&rec.pitch))
    };
    c.num(
        "predicted_point_vibration_total_value",
        rec.predicted_point_vibration_total_value,
        total(|a| a.predicted_weighted_rms),
    );
    c.num(
        "predicted_worst_case_point_vibration_total_value",
        rec.predicted_worst_case_point_vibration_total_value,
        total(|a| a.predicted_worst_case_weighted_rms),
    );
    c.num(
        "point_ratio",
        rec.point_ratio,
        ratio(
            rec.point_vibration_total_value,
            rec.predicted_point_vibration_total_value,
        ),
    );
}
