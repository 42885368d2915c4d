//! Response: acceleration PSDs (track) and line amplitudes (wheels) of the car body at the
//! operator's floor point, from the cached modal model.
//!
//! Per load, [`ResponseModel::new`] fixes a frequency grid and its quadrature weights from the
//! modes ([`grid`]: uniform, with mapped windows at the lightly damped resonances; band edges
//! are nodes) and stores on it the
//! acceleration transfer functions A_oj(f) = −ω² H_oj(f) of every output o to every wheel j, by
//! modal superposition. A speed change then only recombines them with the track's low-rank
//! cross-spectrum: S_o(f) = Σ_r |Σ_j A_oj a_rj|² with a_rj = b_r[side j]·e^{iωx_j/v}
//! (`excitation::track`), a few complex products per grid point (model-notes "Response and metrics"). Wheel lines are
//! evaluated exactly at k·f_w, the 8 wheels combined by their angle model
//! ([`crate::params::WheelPhases`]) and bounded over all angles.
//!
//! [`ResponseModel::evaluate_metrics`] is the fast path the pipeline (`evaluate`) uses for the three
//! outputs of the report: the track part regrouped by axle-delay class (`delay_classes`) and
//! the wheel lines from patterns projected on the modes (`wheel_projection`), both prepared per
//! load. [`ResponseModel::track_psd`] and [`ResponseModel::wheel_lines`] (all four outputs,
//! transfer functions computed on first use) serve the PSD plots, measured tracks and the tests.
//! The IMUs' channels, the floor's and the bogies' ([`ImuSite`]), are displacement outputs for
//! the general routes (`gains`: track gains and each wheel's line response of any output).

pub mod bodies;
mod delay_classes;
mod gains;
pub mod grid;
mod imu;
pub mod peaks;
mod wheel_projection;

use crate::comfort::{line_mean_square, Band, ComfortError, Line, Weighting};
use crate::excitation::track::{axle_phasors, rail_cholesky_factors, PowerLaw, TrackSpectrum};
use crate::excitation::wheel::{WheelExcitation, WheelLine};
use crate::modal::{ModalModel, ModalOutput, EACH_WHEEL};
use crate::model::{car_floor_point, dof_output, AxleId, Dof, Side, Wheel, N_WHEEL};
use crate::params::WeightingScheme;
use crate::params::{Analysis, Config, WheelPhases};
use delay_classes::{DelayClassSums, OutputInput, SharedWeights, N_METRIC};
pub use gains::{TrackGains, WheelLineTerms};
use grid::FrequencyGrid;
pub use imu::{ImuAxis, ImuChannel, ImuSite, BOGIE_SENSOR_POINT_M};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::sync::OnceLock;
pub use wheel_projection::WheelLines;
use wheel_projection::WheelProjection;

/// The car-body outputs the pipeline computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// Vertical acceleration of the operator's floor point (m/s²).
    OperatorVertical,
    /// Vertical acceleration of the car-body c.g., z̈_c (m/s²).
    CarVertical,
    /// Roll acceleration θ̈_c (rad/s²).
    CarRoll,
    /// Pitch acceleration φ̈_c (rad/s²).
    CarPitch,
}

pub const N_OUTPUT: usize = 4;

impl Output {
    pub const ALL: [Output; N_OUTPUT] = [
        Output::OperatorVertical,
        Output::CarVertical,
        Output::CarRoll,
        Output::CarPitch,
    ];

    /// The outputs of the ride report: operator vertical, car roll and car pitch.
    pub const EVALUATED: [Output; 3] =
        [Output::OperatorVertical, Output::CarRoll, Output::CarPitch];

    pub fn index(self) -> usize {
        self as usize
    }

    /// The weighting of the output's weighted rms: Wk (or the thesis's eq. 5.11 form, per
    /// `scheme`) for vertical, We for rotation.
    pub fn weighting(self, scheme: WeightingScheme) -> Weighting {
        match self {
            Output::OperatorVertical | Output::CarVertical => scheme.vertical(),
            Output::CarRoll | Output::CarPitch => scheme.rotational(),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Output::OperatorVertical => "operator_vertical",
            Output::CarVertical => "z_c",
            Output::CarRoll => "theta_c",
            Output::CarPitch => "phi_c",
        }
    }
}

/// Quadrature weights of one output on the grid for the three metrics.
#[derive(Debug, Clone, Copy)]
pub struct MetricWeights<'a> {
    pub overall: &'a [f64],
    pub weighted: &'a [f64],
    pub band: &'a [f64],
}

/// The bands of the metrics, from `analysis`.
#[derive(Debug, Clone, Copy)]
pub struct Bands {
    pub overall: Band,
    pub comfort: Band,
    /// The weighting of the weighted metric over `overall` (`analysis.weighting`).
    pub weighting: WeightingScheme,
}

impl Bands {
    /// The highest frequency any metric integrates, Hz (wheel lines above it do not count).
    pub fn highest_hz(&self) -> f64 {
        self.overall.hi_hz.max(self.comfort.hi_hz)
    }

    pub fn from_config(a: &Analysis) -> Bands {
        Bands {
            overall: Band {
                lo_hz: a.band_low_hz,
                hi_hz: a.band_high_hz,
            },
            comfort: Band {
                lo_hz: a.comfort_band_low_hz,
                hi_hz: a.comfort_band_high_hz,
            },
            weighting: a.weighting,
        }
    }
}

/// Track and wheel mean squares of one output, [overall, weighted, band] (ISO weighting of the
/// output), in (m/s²)² or (rad/s²)².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanSquares {
    pub track: [f64; N_METRIC],
    pub wheel: [f64; N_METRIC],
    /// The wheel part's bound over all wheel angles.
    pub wheel_worst_case: [f64; N_METRIC],
}

/// Per-load response cache: modal model, grid, stored transfer functions, metric weights.
#[derive(Debug, Clone)]
pub struct ResponseModel {
    pub modal: ModalModel,
    pub grid_hz: Vec<f64>,
    pub bands: Bands,
    /// accel_frf[i][o][j] = A_oj(grid_hz[i]), (m/s² or rad/s²) per m of road elevation; built
    /// on first use (the fast path does not need it).
    accel_frf: OnceLock<Vec<[[Complex64; N_WHEEL]; N_OUTPUT]>>,
    outputs: Vec<ModalOutput>,
    weights: GridWeights,
    track_sums: DelayClassSums,
    wheel_projection: WheelProjection,
    delays: AxleDelays,
    coherence: f64,
    /// The power law's waviness w and f^-w on the grid.
    power_law: (f64, Vec<f64>),
}

/// The axle delay phasors e^{iωx_a/v} up to a common phase (which |·|² ignores): axles sit at
/// bogie centre ± d, so e^{iω(x_a − X_F)/v} needs only two sin/cos per frequency.
#[derive(Debug, Clone, Copy)]
struct AxleDelays {
    axle_x_m: [f64; 4],
    /// X_R − X_F and the half wheelbase d, when the axles are symmetric about their bogies.
    bogie_offset_m: Option<(f64, f64)>,
}

impl AxleDelays {
    fn new(axle_x_m: [f64; 4]) -> AxleDelays {
        let [a1, a2, a3, a4] = axle_x_m;
        let (front, rear) = ((a1 + a2) / 2.0, (a3 + a4) / 2.0);
        let half = (a1 - a2) / 2.0;
        let symmetric = ((a3 - a4) / 2.0 - half).abs() <= 1e-12 * half.abs().max(1.0);
        AxleDelays {
            axle_x_m,
            bogie_offset_m: symmetric.then_some((rear - front, half)),
        }
    }

    fn phasors(&self, f_hz: f64, speed_m_per_s: f64) -> [Complex64; 4] {
        match self.bogie_offset_m {
            Some((offset, half)) => {
                let k = 2.0 * PI * f_hz / speed_m_per_s;
                let rear = Complex64::from_polar(1.0, k * offset);
                let d = Complex64::from_polar(1.0, k * half);
                [d, d.conj(), rear * d, rear * d.conj()]
            }
            None => axle_phasors(&self.axle_x_m, speed_m_per_s, f_hz),
        }
    }
}

/// Acceleration spectra of the outputs at one operating point.
#[derive(Debug, Clone)]
pub struct Spectra {
    pub grid_hz: Vec<f64>,
    /// One-sided acceleration PSD per output on `grid_hz` ((m/s²)²/Hz or (rad/s²)²/Hz).
    pub track_psd: [Vec<f64>; N_OUTPUT],
    /// Wheel lines per output (peak acceleration amplitude at k·f_w; for independent wheel
    /// angles the amplitude whose square is the expected one).
    pub wheel_lines: [Vec<Line>; N_OUTPUT],
    /// The lines' bound over all wheel angles.
    pub wheel_lines_worst_case: [Vec<Line>; N_OUTPUT],
}

impl ResponseModel {
    pub fn new(
        config: &Config,
        modal: ModalModel,
        wheels: &WheelExcitation,
    ) -> Result<ResponseModel, ComfortError> {
        let bands = Bands::from_config(&config.analysis);
        let grid = FrequencyGrid::new(&config.analysis, &modal.modes);
        let op = &config.operator_point;
        let outputs: Vec<ModalOutput> = [
            car_floor_point(op.x_m, op.y_m),
            dof_output(Dof::CarVertical),
            dof_output(Dof::CarRoll),
            dof_output(Dof::CarPitch),
        ]
        .iter()
        .map(|c| modal.output(c))
        .collect();
        let grid_weights = GridWeights::new(&grid, bands)?;
        let grid_hz = grid.nodes_hz;
        let w = config.track.waviness;
        let power_law: Vec<f64> = grid_hz.iter().map(|&f| inverse_power(f, w)).collect();
        let evaluated: Vec<ModalOutput> = Output::EVALUATED
            .iter()
            .map(|o| outputs[o.index()].clone())
            .collect();
        // The columns are the responses c_ra to the unit rail factors r at each axle a, so the
        // delay-class products need no per-point combination of wheels.
        let rail_factors = rail_cholesky_factors(1.0, 1.0, config.track.lr_coherence);
        let frf = modal.road_accel_columns(&evaluated, &grid_hz, &rail_axle_inputs(rail_factors));
        let inputs: [OutputInput<'_>; 3] = std::array::from_fn(|k| OutputInput {
            rail_re: std::array::from_fn(|r| std::array::from_fn(|a| frf.re(k, 4 * r + a))),
            rail_im: std::array::from_fn(|r| std::array::from_fn(|a| frf.im(k, 4 * r + a))),
            weighted: grid_weights.weighted(Output::EVALUATED[k]),
        });
        let track_sums = DelayClassSums::new(
            &grid_hz,
            config.axle_x_m(),
            SharedWeights {
                power_law: &power_law,
                overall: &grid_weights.overall,
                band: &grid_weights.band,
            },
            &inputs,
        );
        let evaluated: [&ModalOutput; 3] = std::array::from_fn(|k| &evaluated[k]);
        let wheel_projection = WheelProjection::new(&modal, wheels, &evaluated);
        Ok(ResponseModel {
            modal,
            grid_hz,
            bands,
            accel_frf: OnceLock::new(),
            outputs,
            weights: grid_weights,
            track_sums,
            wheel_projection,
            delays: AxleDelays::new(config.axle_x_m()),
            power_law: (w, power_law),
            coherence: config.track.lr_coherence,
        })
    }

    pub fn weights(&self, output: Output) -> MetricWeights<'_> {
        MetricWeights {
            overall: &self.weights.overall,
            weighted: self.weights.weighted(output),
            band: &self.weights.band,
        }
    }

    /// Acceleration PSDs of all outputs due to the track at speed v (zero when standing).
    pub fn track_psd(&self, track: &TrackSpectrum, speed_m_per_s: f64) -> [Vec<f64>; N_OUTPUT] {
        self.track_power(track, speed_m_per_s, None)
    }

    /// [`track_psd`](Self::track_psd), or with `shares` the metrics' integrand: the cross term
    /// of axles a and b weighted by shares[a][b] (see [`Self::axle_pair_shares`]).
    fn track_power(
        &self,
        track: &TrackSpectrum,
        speed_m_per_s: f64,
        shares: Option<&[[f64; 4]; 4]>,
    ) -> [Vec<f64>; N_OUTPUT] {
        let n = self.grid_hz.len();
        let mut psd: [Vec<f64>; N_OUTPUT] = std::array::from_fn(|_| vec![0.0; n]);
        let accel_frf = self.accel_frf();
        self.fill_track_power(
            &self.grid_hz,
            |i, o| accel_frf[i][o],
            &mut psd,
            track,
            speed_m_per_s,
            shares,
        );
        psd
    }

    /// Fills `psd[o][i]` with output o's track PSD at `grid_hz[i]` from its acceleration
    /// transfer functions `frf_at(i, o)` to the 8 wheels (left untouched when standing).
    fn fill_track_power(
        &self,
        grid_hz: &[f64],
        frf_at: impl Fn(usize, usize) -> [Complex64; N_WHEEL],
        psd: &mut [Vec<f64>],
        track: &TrackSpectrum,
        speed_m_per_s: f64,
        shares: Option<&[[f64; 4]; 4]>,
    ) {
        if !(speed_m_per_s > 0.0) {
            return;
        }
        // Equal rails under the power law: S(f) = S0 (v n0)^w / v · f^-w, with f^-w cached, and
        // the rail factors are √S(f) times fixed unit factors.
        let same_law = match track {
            TrackSpectrum::PowerLaw(p) if p.waviness == self.power_law.0 => Some(p),
            _ => None,
        };
        let unit = rail_cholesky_factors(1.0, 1.0, self.coherence);
        // f^-w is cached on the response's own grid only.
        let cached = std::ptr::eq(grid_hz, self.grid_hz.as_slice());
        let level = same_law.map(|p| power_law_level(p, speed_m_per_s));
        for (i, &f) in grid_hz.iter().enumerate() {
            let phasors = self.delays.phasors(f, speed_m_per_s);
            let (scale, factors) = match level {
                Some(level) if cached => (level * self.power_law.1[i], unit),
                Some(level) => (level * inverse_power(f, self.power_law.0), unit),
                None => {
                    let (s_left, s_right) = track.rail_temporal_psds(f, speed_m_per_s);
                    (1.0, rail_cholesky_factors(s_left, s_right, self.coherence))
                }
            };
            for (o, out) in psd.iter_mut().enumerate() {
                let frf = frf_at(i, o);
                out[i] = scale
                    * match shares {
                        None => factored_power(&frf, &factors, &phasors),
                        Some(shares) => shared_power(&frf, &factors, &phasors, shares),
                    };
            }
        }
    }

    /// A_oj on the grid for all four outputs, computed once on first use.
    fn accel_frf(&self) -> &[[[Complex64; N_WHEEL]; N_OUTPUT]] {
        self.accel_frf.get_or_init(|| {
            let columns = self
                .modal
                .road_accel_columns(&self.outputs, &self.grid_hz, &EACH_WHEEL);
            (0..self.grid_hz.len())
                .map(|i| {
                    std::array::from_fn(|o| {
                        std::array::from_fn(|j| {
                            Complex64::new(columns.re(o, j)[i], columns.im(o, j)[i])
                        })
                    })
                })
                .collect()
        })
    }

    /// Track and wheel mean squares of [`Output::EVALUATED`] at speed v (track part zero when
    /// `track_speed_m_per_s` is 0, i.e. standing or the track switched off).
    ///
    /// Equal rails under the power law take the delay-class sums; any other spectrum (a
    /// measured profile) integrates [`track_psd`](Self::track_psd) with the same weights, its
    /// axle-pair cross terms weighted as the delay classes weight them at creep speeds
    /// (`axle_pair_shares`): the two routes give the same numbers to round-off.
    pub fn evaluate_metrics(
        &self,
        track: &TrackSpectrum,
        track_speed_m_per_s: f64,
        wheels: &WheelExcitation,
        speed_m_per_s: f64,
    ) -> Result<[MeanSquares; 3], ComfortError> {
        let track_ms = self.track_mean_squares(track, track_speed_m_per_s);
        let refs = Output::EVALUATED.map(|o| &self.outputs[o.index()]);
        let lines = self.wheel_projection.lines(
            &self.modal,
            &refs,
            wheels,
            speed_m_per_s,
            self.bands.highest_hz(),
        );
        let b = self.bands;
        let mut out = [MeanSquares {
            track: [0.0; N_METRIC],
            wheel: [0.0; N_METRIC],
            wheel_worst_case: [0.0; N_METRIC],
        }; 3];
        for (k, o) in Output::EVALUATED.iter().enumerate() {
            let metrics = |l: &[Line]| -> Result<[f64; N_METRIC], ComfortError> {
                Ok([
                    line_mean_square(l, b.overall, None)?,
                    line_mean_square(l, b.overall, Some(o.weighting(b.weighting)))?,
                    line_mean_square(l, b.comfort, None)?,
                ])
            };
            out[k] = MeanSquares {
                track: track_ms[k],
                wheel: metrics(&lines.chosen[k])?,
                wheel_worst_case: metrics(&lines.worst_case[k])?,
            };
        }
        Ok(out)
    }

    /// Track mean squares [output][metric] of [`Output::EVALUATED`].
    fn track_mean_squares(
        &self,
        track: &TrackSpectrum,
        speed_m_per_s: f64,
    ) -> [[f64; N_METRIC]; 3] {
        if !(speed_m_per_s > 0.0) {
            return [[0.0; N_METRIC]; 3];
        }
        if let TrackSpectrum::PowerLaw(p) = track {
            if p.waviness == self.power_law.0 {
                let level = power_law_level(p, speed_m_per_s);
                return self.track_sums.mean_squares(level, speed_m_per_s);
            }
        }
        let shares = self.axle_pair_shares(speed_m_per_s);
        let psd = self.track_power(track, speed_m_per_s, shares.as_ref());
        let dot = |w: &[f64], s: &[f64]| w.iter().zip(s).map(|(a, b)| a * b).sum::<f64>();
        Output::EVALUATED.map(|o| {
            let w = self.weights(o);
            let s = &psd[o.index()];
            [dot(w.overall, s), dot(w.weighted, s), dot(w.band, s)]
        })
    }

    /// The share of each axle pair's cross term that the metrics keep at speed v: the
    /// delay-class sums' share of the pair's spacing (`delay_classes`), so that a measured track
    /// drops at creep speeds the same aliased terms as the power law. None when every pair is
    /// kept whole (every speed from about 3 km/h up).
    fn axle_pair_shares(&self, speed_m_per_s: f64) -> Option<[[f64; 4]; 4]> {
        let x = self.delays.axle_x_m;
        let shares: [[f64; 4]; 4] = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                self.track_sums
                    .share_of_spacing((x[a] - x[b]).abs(), speed_m_per_s)
            })
        });
        shares.iter().flatten().any(|&s| s != 1.0).then_some(shares)
    }

    /// Acceleration line amplitudes of all outputs due to the wheel lines, combined by `phases`
    /// (the angles in `lines` are the given ones), with their worst case over all angles.
    pub fn wheel_lines(&self, lines: &[WheelLine], phases: WheelPhases) -> WheelLines<N_OUTPUT> {
        let mut out = WheelLines {
            chosen: std::array::from_fn(|_| Vec::with_capacity(lines.len())),
            worst_case: std::array::from_fn(|_| Vec::with_capacity(lines.len())),
        };
        for line in lines {
            for o in Output::ALL {
                let (chosen, worst_case) =
                    combined_line(line.freq_hz, &self.line_response(o, line), phases);
                out.chosen[o.index()].push(chosen);
                out.worst_case[o.index()].push(worst_case);
            }
        }
        out
    }

    /// Track PSDs and wheel lines together.
    pub fn spectra(
        &self,
        track: &TrackSpectrum,
        speed: f64,
        lines: &[WheelLine],
        phases: WheelPhases,
    ) -> Spectra {
        let wheel = self.wheel_lines(lines, phases);
        Spectra {
            grid_hz: self.grid_hz.clone(),
            track_psd: self.track_psd(track, speed),
            wheel_lines: wheel.chosen,
            wheel_lines_worst_case: wheel.worst_case,
        }
    }
}

/// One line's amplitude from each wheel's complex part, combined by `phases`, and its bound over
/// all wheel angles (the parts' magnitudes summed).
fn combined_line(freq_hz: f64, each: &[Complex64; N_WHEEL], phases: WheelPhases) -> (Line, Line) {
    let amplitude = match phases {
        WheelPhases::Independent => each.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt(),
        WheelPhases::Given | WheelPhases::Aligned => each.iter().sum::<Complex64>().norm(),
    };
    let bound: f64 = each.iter().map(|x| x.norm()).sum();
    (
        Line { freq_hz, amplitude },
        Line {
            freq_hz,
            amplitude: bound,
        },
    )
}

/// ℓ(v) = S0 (v n0)^w / v: the power law's temporal PSD is ℓ(v)·f^-w.
fn power_law_level(p: &PowerLaw, speed_m_per_s: f64) -> f64 {
    p.s0_m3 * (speed_m_per_s * p.n0_cyc_per_m).powf(p.waviness) / speed_m_per_s
}

/// f^-w, by repeated multiplication when the waviness is a whole number (w = 2 by default):
/// the grid takes thousands of these per load, and `powf` costs a log and an exp each.
fn inverse_power(f: f64, w: f64) -> f64 {
    if w == w.round() && w.abs() <= 16.0 {
        f.powi(-(w as i32))
    } else {
        f.powf(-w)
    }
}

/// Wheel indices of the left and right tyre of each axle.
const AXLE_WHEELS: [(usize, usize); 4] = axle_wheel_indices();

const fn axle_wheel_indices() -> [(usize, usize); 4] {
    let mut out = [(0, 0); 4];
    let mut a = 0;
    while a < 4 {
        let axle = AxleId::ALL[a];
        out[a] = (
            Wheel {
                axle,
                side: Side::Left,
            }
            .index(),
            Wheel {
                axle,
                side: Side::Right,
            }
            .index(),
        );
        a += 1;
    }
    out
}

/// The road inputs of the unit rail factors at each axle, combination 4r + a: rail factor
/// b_r (`rail_cholesky_factors`) under axle a's two wheels, nothing elsewhere.
fn rail_axle_inputs(rail_factors: [[f64; 2]; 2]) -> [[f64; N_WHEEL]; 8] {
    std::array::from_fn(|k| {
        let ([left, right], (l, r)) = (rail_factors[k / 4], AXLE_WHEELS[k % 4]);
        let mut w = [0.0; N_WHEEL];
        w[l] = left;
        w[r] = right;
        w
    })
}

/// Σ_r |Σ_j A_j a_rj|² with a_rj = b_r[side of j]·e_(axle of j): the two rail factors of
/// `rail_cholesky_factors`, the second of which has no right-rail part.
fn factored_power(
    frf: &[Complex64; N_WHEEL],
    factors: &[[f64; 2]; 2],
    phasors: &[Complex64; 4],
) -> f64 {
    let (first, left, b2_left) = axle_terms(frf, factors, phasors);
    let sum = |x: [Complex64; 4]| x.iter().sum::<Complex64>();
    sum(first).norm_sqr() + b2_left * b2_left * sum(left).norm_sqr()
}

/// [`factored_power`] with the cross term of axles a and b weighted by shares[a][b] (1 on the
/// diagonal): Σ_r Σ_a Σ_b s_ab·Re(x_ra·x̄_rb), x_ra the delayed response to rail factor r
/// under axle a. With every share 1 it is |Σ_a x_ra|² summed over r.
fn shared_power(
    frf: &[Complex64; N_WHEEL],
    factors: &[[f64; 2]; 2],
    phasors: &[Complex64; 4],
    shares: &[[f64; 4]; 4],
) -> f64 {
    let (first, left, b2_left) = axle_terms(frf, factors, phasors);
    let mut power = 0.0;
    for x in [first, left.map(|l| l * b2_left)] {
        for a in 0..4 {
            for b in 0..4 {
                power += shares[a][b] * (x[a] * x[b].conj()).re;
            }
        }
    }
    power
}

/// Per axle a: x_1a = (A_left·b1_left + A_right·b1_right)·e_a, the delayed left-wheel response
/// A_left·e_a (rail factor 2 is b2_left times it), and b2_left.
fn axle_terms(
    frf: &[Complex64; N_WHEEL],
    factors: &[[f64; 2]; 2],
    phasors: &[Complex64; 4],
) -> ([Complex64; 4], [Complex64; 4], f64) {
    let [[b1_left, b1_right], [b2_left, b2_right]] = *factors;
    debug_assert_eq!(b2_right, 0.0);
    let zero = Complex64::new(0.0, 0.0);
    let (mut first, mut left) = ([zero; 4], [zero; 4]);
    for (a, &(l, r)) in AXLE_WHEELS.iter().enumerate() {
        let (dl, dr) = (frf[l] * phasors[a], frf[r] * phasors[a]);
        first[a] = dl * b1_left + dr * b1_right;
        left[a] = dl;
    }
    (first, left, b2_left)
}

/// The metric weights on one grid: overall and band weights are the same for all outputs and
/// each weighting is evaluated once (|W(f)| is the costly part).
#[derive(Debug, Clone)]
struct GridWeights {
    overall: Vec<f64>,
    band: Vec<f64>,
    weighted: Vec<(Weighting, Vec<f64>)>,
    scheme: WeightingScheme,
}

impl GridWeights {
    fn new(grid: &FrequencyGrid, bands: Bands) -> Result<GridWeights, ComfortError> {
        let scheme = bands.weighting;
        let mut weighted: Vec<(Weighting, Vec<f64>)> = Vec::new();
        for o in Output::ALL {
            let weighting = o.weighting(scheme);
            if !weighted.iter().any(|(w, _)| *w == weighting) {
                let w = grid.band_weights(bands.overall, Some(weighting))?;
                weighted.push((weighting, w));
            }
        }
        Ok(GridWeights {
            overall: grid.band_weights(bands.overall, None)?,
            band: grid.band_weights(bands.comfort, None)?,
            weighted,
            scheme,
        })
    }

    /// The weights of `o`'s weighting (every output's weighting is in the table).
    fn weighted(&self, o: Output) -> &[f64] {
        self.weighted
            .iter()
            .find(|(w, _)| *w == o.weighting(self.scheme))
            .map_or(&[], |(_, w)| w)
    }
}

#[cfg(test)]
mod tests;
