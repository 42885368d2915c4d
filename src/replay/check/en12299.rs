//! `replay --check` of the EN 12299 readings (`/ride/en12299`): the bag's recorded IMU
//! messages, in the order the node received them, go through a fresh copy of the node's EN 12299
//! meter ([`En12299Side`], the node's gap limit), and each recorded reading must be the
//! recomputed one in everything the IMU alone decides: stamp, C_C and presence per axis, and the
//! latest zone (status, span, a_P95 and presence per axis, N_MV, scale, lower bound). The
//! predicted fields depend on the live node's evaluations (see the parent module) and are not
//! compared.

use super::pairs::Pairs;
use super::{CheckReport, Compare};
use crate::engine::en12299::En12299Side;
use crate::meter::MeterError;
use crate::msg::{Imu, RideComfortEn12299};
use crate::node_config::settings::NodeSettings;

/// The meter run over the recorded IMU and the recorded readings, in bag order.
pub(super) struct En12299Check {
    side: En12299Side,
    frame_id: String,
    pairs: Pairs<RideComfortEn12299>,
}

impl En12299Check {
    pub(super) fn new(settings: &NodeSettings) -> Result<En12299Check, MeterError> {
        Ok(En12299Check {
            side: En12299Side::new(settings.measured.gap_limit_s)?,
            frame_id: settings.frame_id.clone(),
            pairs: Pairs::new(),
        })
    }

    /// One recorded IMU message.
    pub(super) fn imu(&mut self, imu: &Imu) {
        let readings = self.side.on_imu(imu, &self.frame_id);
        self.pairs.imu(readings);
    }

    /// One recorded reading, logged at `log_time_ns`.
    pub(super) fn reading(&mut self, log_time_ns: u64, msg: RideComfortEn12299) {
        self.pairs.recorded_at(log_time_ns, msg);
    }

    /// Recorded readings so far.
    pub(super) fn recorded(&self) -> usize {
        self.pairs.recorded()
    }

    /// Compares every recorded reading (on `topic`) into `report`.
    pub(super) fn finish(
        &self,
        report: &mut CheckReport,
        tolerance: f64,
        keep: usize,
        topic: &str,
    ) {
        self.pairs
            .finish(report, tolerance, keep, topic, "reading", |c, rec, want| {
                if let Some(want) = want {
                    same_reading(c, rec, want);
                }
            });
    }
}

/// The fields the IMU alone decides.
fn same_reading(c: &mut Compare<'_>, rec: &RideComfortEn12299, want: &RideComfortEn12299) {
    let ns = |t: &ros2_client::builtin_interfaces::Time| t.to_nanos().to_string();
    c.text(
        "header.stamp",
        ns(&rec.header.stamp),
        ns(&want.header.stamp),
    );
    c.text("zone_start", ns(&rec.zone_start), ns(&want.zone_start));
    c.text("zone_end", ns(&rec.zone_end), ns(&want.zone_end));
    for (f, a, b) in [
        ("c_cx_present", rec.c_cx_present, want.c_cx_present),
        ("c_cy_present", rec.c_cy_present, want.c_cy_present),
        ("c_cz_present", rec.c_cz_present, want.c_cz_present),
        ("a_xp95_present", rec.a_xp95_present, want.a_xp95_present),
        ("a_yp95_present", rec.a_yp95_present, want.a_yp95_present),
        ("a_zp95_present", rec.a_zp95_present, want.a_zp95_present),
    ] {
        c.text(f, a.to_string(), b.to_string());
    }
    for (f, a, b) in [
        ("zone_status", rec.zone_status, want.zone_status),
        ("n_mv_scale", rec.n_mv_scale, want.n_mv_scale),
    ] {
        c.text(f, a.to_string(), b.to_string());
    }
    c.text(
        "n_mv_scale_words",
        rec.n_mv_scale_words.clone(),
        want.n_mv_scale_words.clone(),
    );
    for (f, a, b) in [
        ("c_cx", rec.c_cx, want.c_cx),
        ("c_cy", rec.c_cy, want.c_cy),
        ("c_cz", rec.c_cz, want.c_cz),
        ("a_xp95", rec.a_xp95, want.a_xp95),
        ("a_yp95", rec.a_yp95, want.a_yp95),
        ("a_zp95", rec.a_zp95, want.a_zp95),
        ("n_mv", rec.n_mv, want.n_mv),
        (
            "n_mv_lower_bound",
            rec.n_mv_lower_bound,
            want.n_mv_lower_bound,
        ),
    ] {
        c.num(f, a, b);
    }
}
