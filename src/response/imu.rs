//! The IMUs a car may carry and the three channels each measures: the floor IMU behind the
//! operator (the report's outputs) and one optional IMU per bogie. A channel names a
//! displacement output of the model ([`ResponseModel::imu_output`]), so the general response
//! routes ([`ResponseModel::track_gains_of`], [`ResponseModel::wheel_line_terms_of`]) give its
//! track gains and each wheel's line response like any other output's.
//!
//! The model's responses are accelerations; an IMU measures specific force on its vertical axis
//! and angular RATES about x and y, so a roll or pitch component at f is the acceleration's
//! divided by iω ([`ImuChannel::measured`]).
//!
//! Bogie sensor point: the thesis's eq. 4.21 moves the bogie's vertical response to the
//! measurement point by z_b + l_2·φ_b + a_2·θ_b, but gives no values of l_2 and a_2, so the
//! bogie IMUs sit at the bogie c.g. ([`BOGIE_SENSOR_POINT_M`], docs/model-notes.md "Bogie
//! IMUs").

use super::{Output, ResponseModel};
use crate::modal::ModalOutput;
use crate::model::{bogie_point, dof_output, BogieId, Dof};
use num_complex::Complex64;
use std::f64::consts::PI;

/// The bogie IMU's point (l_2, a_2) from the bogie c.g., longitudinal and transverse (m): the
/// c.g. itself, since the thesis names these distances without giving them.
pub const BOGIE_SENSOR_POINT_M: (f64, f64) = (0.0, 0.0);

/// Where an IMU sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImuSite {
    /// The car-body floor behind the operator (`operator_point`).
    Floor,
    /// The front bogie (axles 1, 2).
    BogieFront,
    /// The rear bogie (axles 3, 4).
    BogieRear,
}

/// The axis of one IMU channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImuAxis {
    /// Vertical acceleration at the sensor point (m/s²; the IMU adds gravity).
    Vertical,
    /// Roll θ of the site's body, measured as a rate (rad/s).
    Roll,
    /// Pitch φ of the site's body (nose-up), measured as a rate (rad/s).
    Pitch,
}

/// One channel of one IMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub struct ImuChannel {
    pub site: ImuSite,
    pub axis: ImuAxis,
}

impl ImuSite {
    pub const ALL: [ImuSite; 3] = [ImuSite::Floor, ImuSite::BogieFront, ImuSite::BogieRear];
    pub const BOGIES: [ImuSite; 2] = [ImuSite::BogieFront, ImuSite::BogieRear];

    /// The site's channels: vertical, roll, pitch.
    pub fn channels(self) -> [ImuChannel; 3] {
        [ImuAxis::Vertical, ImuAxis::Roll, ImuAxis::Pitch]
            .map(|axis| ImuChannel { site: self, axis })
    }

    /// The bogie an IMU sits on (none for the floor).
    pub fn bogie(self) -> Option<BogieId> {
        match self {
            ImuSite::Floor => None,
            ImuSite::BogieFront => Some(BogieId::Front),
            ImuSite::BogieRear => Some(BogieId::Rear),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ImuSite::Floor => "floor",
            ImuSite::BogieFront => "bogie_front",
            ImuSite::BogieRear => "bogie_rear",
        }
    }
}

impl ImuChannel {
    /// Whether the IMU measures this channel as a rate (roll and pitch).
    pub fn is_rate(self) -> bool {
        self.axis != ImuAxis::Vertical
    }

    /// The measured quantity's complex amplitude at `freq_hz` from the acceleration's `accel`:
    /// the same for the vertical axis, divided by iω for a rate (exact integration).
    pub fn measured(self, accel: Complex64, freq_hz: f64) -> Complex64 {
        if self.is_rate() {
            accel / Complex64::new(0.0, 2.0 * PI * freq_hz)
        } else {
            accel
        }
    }

    /// The report's output of a floor channel (the floor IMU measures [`Output::EVALUATED`]).
    pub fn output(self) -> Option<Output> {
        (self.site == ImuSite::Floor).then(|| floor_output(self.axis))
    }

    /// e.g. `bogie_front_roll`.
    pub fn name(self) -> String {
        let axis = match self.axis {
            ImuAxis::Vertical => "vertical",
            ImuAxis::Roll => "roll",
            ImuAxis::Pitch => "pitch",
        };
        format!("{}_{axis}", self.site.name())
    }
}

/// The floor IMU's channel on `axis`: the operator point's vertical, the car body's roll and
/// pitch.
fn floor_output(axis: ImuAxis) -> Output {
    match axis {
        ImuAxis::Vertical => Output::OperatorVertical,
        ImuAxis::Roll => Output::CarRoll,
        ImuAxis::Pitch => Output::CarPitch,
    }
}

impl ResponseModel {
    /// The channel's displacement output projected on the modes: the floor's are the report's
    /// outputs; a bogie's vertical is its sensor point ([`BOGIE_SENSOR_POINT_M`]), its roll and
    /// pitch θ_bj and φ_bj.
    pub fn imu_output(&self, channel: ImuChannel) -> ModalOutput {
        let Some(bogie) = channel.site.bogie() else {
            return self.outputs[floor_output(channel.axis).index()].clone();
        };
        let c = match channel.axis {
            ImuAxis::Vertical => {
                let (l2, a2) = BOGIE_SENSOR_POINT_M;
                bogie_point(bogie, l2, a2)
            }
            ImuAxis::Roll => dof_output(Dof::BogieRoll(bogie)),
            ImuAxis::Pitch => dof_output(Dof::BogiePitch(bogie)),
        };
        self.modal.output(&c)
    }

    /// [`imu_output`](Self::imu_output) of each channel, for the general routes.
    pub fn imu_outputs(&self, channels: &[ImuChannel]) -> Vec<ModalOutput> {
        channels.iter().map(|c| self.imu_output(*c)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::track::TrackSpectrum;
    use crate::excitation::wheel::WheelExcitation;
    use crate::params::Config;

    fn response(config: &Config) -> ResponseModel {
        super::super::tests::with_table_damping(config)
    }

    #[test]
    fn floor_channels_give_the_outputs_gains_and_bogie_channels_the_bogie_dofs_spectra() {
        let config = Config::mr73();
        let r = response(&config);
        let track = TrackSpectrum::from_config(&config).expect("track");
        let wheels = WheelExcitation::from_config(&config);
        let v = 16.0;
        let lines = wheels.lines(v, 20.0);
        let freqs: Vec<f64> = (1..200).map(|i| 0.1 * i as f64).collect();
        // The floor through the general route is the Output route, bit for bit.
        let floor = ImuSite::Floor.channels();
        let general = r.track_gains_of(&track, v, &freqs, &r.imu_outputs(&floor));
        let by_output = r.track_gains(&track, v, &freqs, &Output::EVALUATED);
        assert_eq!(general, by_output);
        assert_eq!(
            r.wheel_line_terms_of(&lines, &r.imu_outputs(&floor)),
            r.wheel_line_terms(&lines, &Output::EVALUATED)
        );
        // A bogie's channels against its DOFs' spectra by `dof_spectra`'s own route (the PSD
        // from the shared track factorisation, the lines combined for independent angles).
        for site in ImuSite::BOGIES {
            let b = site.bogie().expect("bogie");
            let dofs = [Dof::BogieVertical(b), Dof::BogieRoll(b), Dof::BogiePitch(b)];
            let spectra = r.dof_spectra(&dofs, &freqs, &track, v, &lines, wheels.phases());
            let outs = r.imu_outputs(&site.channels());
            let gains = r.track_gains_of(&track, v, &freqs, &outs);
            let terms = r.wheel_line_terms_of(&lines, &outs);
            for (c, s) in spectra.iter().enumerate() {
                let top = s.track_psd.iter().fold(0.0f64, |m, x| m.max(*x));
                assert!(top > 0.0, "{site:?} channel {c} has a track response");
                for (g, want) in gains[c].iter().zip(&s.track_psd) {
                    assert!(
                        (g.psd() - want).abs() <= 1e-9 * top,
                        "{} vs {want}",
                        g.psd()
                    );
                }
                for (t, want) in terms[c].iter().zip(&s.wheel_lines) {
                    let amplitude = t.each_wheel.iter().map(|x| x.norm_sqr()).sum::<f64>();
                    let rel = (amplitude.sqrt() - want.amplitude).abs() / want.amplitude;
                    assert!(rel < 1e-12, "line at {} Hz: {rel}", t.freq_hz);
                }
            }
        }
    }

    #[test]
    fn a_rate_channel_is_the_acceleration_over_i_omega() {
        let [vertical, roll, _] = ImuSite::BogieRear.channels();
        let a = Complex64::new(3.0, -4.0);
        assert_eq!(vertical.measured(a, 2.0), a);
        let rate = roll.measured(a, 2.0);
        assert!((rate * Complex64::new(0.0, 4.0 * PI) - a).norm() < 1e-15);
        assert_eq!(roll.name(), "bogie_rear_roll");
        assert_eq!(roll.output(), None);
        assert_eq!(
            ImuSite::Floor.channels()[2].output(),
            Some(Output::CarPitch)
        );
    }
}
