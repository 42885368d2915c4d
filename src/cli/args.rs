//! Command-line arguments of `metro_ride` (clap). Speeds are km/h here, at the human edge
//! (`--speed-kmh`), or m/s with `--speed-m-per-s`; everything inside the library is SI.

use crate::model::{Body, Motion};
use crate::params::{Config, DampingModel, WheelPhases};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "metro_ride",
    version,
    about = "Ride vibration of the MR-73 rubber-tyred metro car: modes, transfer functions, ISO 2631-1 comfort",
    long_about = "Ride vibration of the MR-73 rubber-tyred metro car (23-DOF model of the thesis).\n\
                  Units: SI everywhere (m, kg, Hz, m/s², rad/s²) except speeds given in km/h on the command line.\n\
                  Without --config the built-in config/mr73.yaml is used."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Args)]
pub struct Common {
    /// Model configuration (YAML, SI units); default: the built-in MR-73 config/mr73.yaml.
    #[arg(long, value_name = "FILE", global = true)]
    pub config: Option<PathBuf>,
    /// Passenger load as a fraction of the rated load (1.0 = 160 passengers; range 0..load.max_fraction).
    #[arg(long, default_value_t = 1.0, global = true)]
    pub load: f64,
    #[command(flatten)]
    pub model: ModelChoice,
}

/// The modelling choices every evaluating command takes on top of the configuration.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct ModelChoice {
    /// How the wheels' angles combine (overrides wheels.phases): independent (expected value
    /// over random angles), given (wheels.phase_rad) or aligned (every angle 0).
    #[arg(long, value_enum, value_name = "MODEL", global = true)]
    pub wheel_phases: Option<WheelPhasesArg>,
    /// Damping of the modes (overrides damping.model): modal (Table 4.3's ratios) or elements
    /// (Table 4.1's dampers as printed).
    #[arg(long, value_enum, value_name = "MODEL", global = true)]
    pub damping: Option<DampingArg>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WheelPhasesArg {
    Independent,
    Given,
    Aligned,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DampingArg {
    Modal,
    Elements,
}

impl ModelChoice {
    /// The configuration with these choices applied.
    pub fn apply(self, mut config: Config) -> Config {
        if let Some(p) = self.wheel_phases {
            config.wheels.phases = match p {
                WheelPhasesArg::Independent => WheelPhases::Independent,
                WheelPhasesArg::Given => WheelPhases::Given,
                WheelPhasesArg::Aligned => WheelPhases::Aligned,
            };
        }
        if let Some(d) = self.damping {
            config.damping.model = match d {
                DampingArg::Modal => DampingModel::Modal,
                DampingArg::Elements => DampingModel::Elements,
            };
        }
        config
    }
}

#[derive(Debug, Args)]
pub struct Speed {
    /// Forward speed in km/h.
    #[arg(long, value_name = "KM/H", conflicts_with = "speed_m_per_s")]
    pub speed_kmh: Option<f64>,
    /// Forward speed in m/s (instead of --speed-kmh).
    #[arg(long, value_name = "M/S")]
    pub speed_m_per_s: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Table,
    Json,
    Csv,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DataFormat {
    Csv,
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReportFormat {
    Table,
    Json,
}

/// The objective of the study's optimisers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ObjectiveArg {
    /// a_wz + 0.63·a_wθ + 0.40·a_wφ (m/s²).
    WeightedSum,
    /// √(a_wz² + (0.63·a_wθ)² + (0.40·a_wφ)²) (m/s²).
    PointVibrationTotalValue,
    /// a_wz alone (m/s²).
    WeightedVertical,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The 23 damped modes (f_n, f_d in Hz, ζ) with the thesis's Table 4.3 value beside each.
    Modes {
        #[command(flatten)]
        common: Common,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Table)]
        format: TableFormat,
    },
    /// Transfer-function magnitudes |H(f)| of DOFs or car-floor points to a road input.
    ///
    /// Displacement per unit road displacement (m/m, rad/m for angles), like Figs. 4.1-4.3.
    Frf {
        #[command(flatten)]
        common: Common,
        /// Comma-separated DOFs in thesis notation: z_a1..4, theta_a1..4, y_a1..4, z_bF, z_bR,
        /// y_bF, y_bR, theta_bF, theta_bR, phi_bF, phi_bR, z_c, theta_c, phi_c.
        #[arg(long, value_delimiter = ',', default_value = "z_c,z_bF,z_a1")]
        dof: Vec<String>,
        /// Vertical car-floor point(s) `x,y` in m from the car c.g. (x forward, y left); repeatable.
        #[arg(long, value_name = "X,Y")]
        point: Vec<String>,
        /// Road input: `identical` (same vertical input at all 8 wheels), `roll` (left up,
        /// right down) or one wheel, e.g. `axle1_left`.
        #[arg(long, default_value = "identical")]
        input: String,
        /// First frequency (Hz).
        #[arg(long, default_value_t = 0.1)]
        from: f64,
        /// Last frequency (Hz).
        #[arg(long, default_value_t = 40.0)]
        to: f64,
        /// Frequency step (Hz).
        #[arg(long, default_value_t = 0.01)]
        step: f64,
        /// Output format on stdout.
        #[arg(long, value_enum, default_value_t = DataFormat::Csv)]
        format: DataFormat,
        /// Also draw a log-log SVG figure.
        #[arg(long, value_name = "SVG")]
        plot: Option<PathBuf>,
    },
    /// All ride metrics at one operating point: overall / weighted / 4-8 Hz band rms of the
    /// operator floor point (vertical, m/s²) and car roll and pitch (rad/s²), track / wheel / total.
    Rms {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        speed: Speed,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ReportFormat::Table)]
        format: ReportFormat,
    },
    /// Acceleration PSDs at the operator point (track part) and the wheel lines.
    Psd {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        speed: Speed,
        /// Write the PSDs as CSV (frequency Hz, PSD (m/s²)²/Hz or (rad/s²)²/Hz per output).
        #[arg(long, value_name = "CSV")]
        csv: Option<PathBuf>,
        /// Draw the vertical PSDs (log-log) with the wheel lines as markers.
        #[arg(long, value_name = "SVG")]
        plot: Option<PathBuf>,
        /// The PSD of one body instead of the operator point: car, front-bogie, rear-bogie,
        /// axle1..axle4 (at its mass centre, 0.1-40 Hz; default car when --axis is given).
        #[arg(long, value_name = "BODY", value_parser = parse_body)]
        body: Option<Body>,
        /// The body's motion: vertical, pitch, roll or lateral (default vertical when --body is
        /// given).
        #[arg(long, value_name = "AXIS", value_parser = parse_motion)]
        axis: Option<Motion>,
    },
    /// Metrics against speed, with the speeds where a wheel harmonic meets a mode.
    Sweep {
        #[command(flatten)]
        common: Common,
        /// Speed range in km/h as FROM:TO:STEP.
        #[arg(long, value_name = "FROM:TO:STEP", default_value = "20:90:1")]
        speed_kmh: String,
        /// Draw weighted rms against speed.
        #[arg(long, value_name = "SVG")]
        plot: Option<PathBuf>,
        /// Write the table as CSV to this file (default: a table on stdout).
        #[arg(long, value_name = "CSV")]
        csv: Option<PathBuf>,
    },
    /// The parametric sensitivity study of the thesis's chapter 5 (secs. 5.3-5.4).
    ///
    /// Speed 45/60/75 km/h at 100 % load, load 0/50/100 % at 60 km/h, and the 14 design
    /// parameters at 80/100/120 % of nominal at 60 km/h, 100 % load; the optimal set of sec. 5.4
    /// and a continuous optimum over the same box. Writes cases.csv, study.json, summary.md
    /// and SVG bar charts (Figs. 5.1-5.17 and an overview) into --out.
    Study {
        /// Model configuration (YAML, SI units); default: the built-in MR-73 config.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Output directory (created if needed).
        #[arg(long, value_name = "DIR", default_value = "study_out")]
        out: PathBuf,
        /// What the optimisers minimise.
        #[arg(long, value_enum, default_value_t = ObjectiveArg::WeightedSum)]
        objective: ObjectiveArg,
        /// Evaluation budget of the continuous optimiser.
        #[arg(long, default_value_t = 400)]
        max_evaluations: usize,
        #[command(flatten)]
        model: ModelChoice,
    },
    /// The validation report: every numeric result of the thesis (config/thesis_results.yaml)
    /// beside the model's, under the default configuration and its variants (the thesis's
    /// weighting, the operator point at x = 7.0 m), with verdicts. Writes DIR/validation.md.
    Validate {
        /// Model configuration (YAML, SI units); default: the built-in MR-73 config.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Output directory (created if needed); the default rewrites docs/validation.md.
        #[arg(long, value_name = "DIR", default_value = "docs")]
        out: PathBuf,
    },
    /// Speed advice for a load: the speed band that minimises the predicted weighted vertical
    /// rms, and the speeds where a wheel harmonic excites a lightly damped mode.
    Advise {
        #[command(flatten)]
        common: Common,
        /// Lowest speed of the operating range, km/h.
        #[arg(long, default_value_t = 30.0)]
        from_kmh: f64,
        /// Highest speed of the operating range, km/h.
        #[arg(long, default_value_t = 80.0)]
        to_kmh: f64,
        /// Sweep step, km/h.
        #[arg(long, default_value_t = 0.5)]
        step_kmh: f64,
        /// Current speed, km/h: adds the prediction and resonance check there.
        #[arg(long, value_name = "KM/H")]
        speed_kmh: Option<f64>,
        /// Resonance margin: warn when |k·f_w − f_n| <= margin·f_n.
        #[arg(long, default_value_t = 0.05)]
        margin: f64,
        /// Wheel harmonics k·f_w checked, k = 1..=N.
        #[arg(long, default_value_t = 2)]
        harmonics: usize,
        /// The band keeps speeds within this fraction of the lowest rms.
        #[arg(long, default_value_t = 0.1)]
        tolerance: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ReportFormat::Table)]
        format: ReportFormat,
    },
    /// Replay a rosbag2 MCAP bag's speed and load through the node's decision logic; write the
    /// outputs to a bag and/or check the bag's recorded outputs (see docs/bags.md). Several
    /// bags (a fleet's cars) replay in parallel, one per core, with the total rate at the end.
    Replay {
        /// The bag directories (or .mcap files) to read.
        #[arg(required = true, num_args = 1..)]
        bags: Vec<PathBuf>,
        /// Model configuration (YAML); default: the built-in MR-73 config/mr73.yaml.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Write the replayed outputs to this new bag directory (several bags: into this
        /// directory, one new bag per input, named after it).
        #[arg(long, value_name = "OUT_BAG")]
        out: Option<PathBuf>,
        /// Check every recorded /ride/comfort and /ride/rms message of BAG against a
        /// re-evaluation at its own operating point (speed, load_fraction), and every
        /// /ride/measured window against the recorded IMU through the meter; exit 1 on a
        /// deviation above --tolerance.
        #[arg(long)]
        check: bool,
        /// Largest relative deviation accepted by --check.
        #[arg(long, default_value_t = 1e-9)]
        tolerance: f64,
        /// Pace the replay: log time runs N times faster than wall time.
        #[arg(long, value_name = "N", conflicts_with = "as_fast_as_possible")]
        speedup: Option<f64>,
        /// No pacing (the default).
        #[arg(long)]
        as_fast_as_possible: bool,
        /// Speed topic (std_msgs/msg/Float64, m/s).
        #[arg(long, default_value = "/train/speed")]
        speed_topic: String,
        /// Load topic (std_msgs/msg/Float64, fraction of rated load).
        #[arg(long, default_value = "/train/load")]
        load_topic: String,
        /// Floor-IMU topic (sensor_msgs/msg/Imu): through the node's meter when the bag has it.
        #[arg(long, default_value = "/ride/measured/imu")]
        imu_topic: String,
        #[command(flatten)]
        model: ModelChoice,
    },
    /// Write a synthetic measured record to a rosbag2 MCAP bag: the floor IMU behind the operator
    /// as the model predicts it (sensor_msgs/msg/Imu on /ride/measured/imu) with /train/speed and
    /// /train/load, a complete input for `replay` and the node (see docs/synthetic.md).
    Synth(SynthArgs),
    /// The fleet control centre: an embedded Zenoh router that takes every car's ride outputs
    /// (`metro/<line>/<car_id>/ride/*`), publishes `metro/fleet/summary` and serves the fleet page
    /// (see docs/fleet.md). Stops cleanly on SIGINT/SIGTERM.
    Fleet(FleetArgs),
    /// The measured-vibration meter on a CSV of accelerometer samples, its window as JSON
    /// (docs/meter.md). Columns stamp_s, vertical_m_per_s2, roll_rate_rad_per_s,
    /// pitch_rate_rad_per_s (header row; an empty field is an absent axis).
    #[command(name = "meter-csv", hide = true)]
    MeterCsv {
        /// The samples CSV.
        csv: PathBuf,
        /// The first SETTLE_S seconds are a separate window, reported as `settling`.
        #[arg(long, default_value_t = 0.0)]
        settle_s: f64,
        /// Comma-separated frequencies (Hz) whose line mean squares the window reports.
        #[arg(long, value_delimiter = ',')]
        lines_hz: Vec<f64>,
        /// EN 12299 instead (docs/en12299.md): columns stamp_s, longitudinal_m_per_s2,
        /// lateral_m_per_s2, vertical_m_per_s2; the report as JSON.
        #[arg(long, conflicts_with_all = ["settle_s", "lines_hz"])]
        en12299: bool,
    },
    /// The node's meter on a bag: its floor-IMU messages (sensor_msgs/msg/Imu) against the
    /// prediction for the speed and load it holds, window by window (docs/measured.md).
    Measure {
        /// The bag directory (or its .mcap file).
        bag: PathBuf,
        /// Model configuration YAML (default: the built-in MR-73 one).
        #[arg(long)]
        config: Option<PathBuf>,
        /// The IMU topic.
        #[arg(long, default_value = "/ride/measured/imu")]
        imu_topic: String,
        /// The speed topic (std_msgs/msg/Float64, m/s).
        #[arg(long, default_value = "/train/speed")]
        speed_topic: String,
        /// The load topic (std_msgs/msg/Float64, fraction of the rated load).
        #[arg(long, default_value = "/train/load")]
        load_topic: String,
        /// Window length in the IMU's stamps (s; default the node's measured_window_s).
        #[arg(long)]
        window: Option<f64>,
        /// Print the RideMeasured messages as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Also draw the 1 s running rms of each axis over time against the prediction in
        /// force (expected and worst case) into this SVG file.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// EN 12299 comfort instead: C_Cx, C_Cy, C_Cz (5 s rms every second, Wd, Wd, Wb) and
        /// the mean comfort N_MV per 5-minute zone, with the prediction (docs/en12299.md).
        #[arg(long)]
        en12299: bool,
    },
    /// Which tyre: each tyre's out-of-roundness and rolling radius from a bag's IMUs (floor and
    /// bogies) by order tracking against the model's line of each tyre (see docs/tyres.md).
    Tyres {
        /// The bag directory (or its .mcap file).
        bag: PathBuf,
        /// Model configuration YAML (default: the built-in MR-73 one).
        #[arg(long)]
        config: Option<PathBuf>,
        /// The IMU topics to use, comma-separated (default: every one of /ride/measured/imu,
        /// /ride/measured/bogie_front/imu and /ride/measured/bogie_rear/imu the bag holds).
        #[arg(long, value_delimiter = ',', value_name = "TOPICS")]
        imu_topics: Vec<String>,
        /// The speed topic (std_msgs/msg/Float64, m/s).
        #[arg(long, default_value = "/train/speed")]
        speed_topic: String,
        /// The load topic (std_msgs/msg/Float64, fraction of the rated load).
        #[arg(long, default_value = "/train/load")]
        load_topic: String,
        /// The motion used: the last this many seconds of revolutions above --min-speed-kmh.
        #[arg(long, default_value_t = crate::tyres::DEFAULT_SPAN_S)]
        span: f64,
        /// Slowest revolution counted (km/h).
        #[arg(long, default_value_t = crate::tyres::DEFAULT_MIN_SPEED_M_PER_S * crate::units::KMH_PER_M_PER_S)]
        min_speed_kmh: f64,
        /// Print the estimate as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Also draw the harmonic-1 order spectrum with each tyre's line marked into this SVG.
        #[arg(long, value_name = "SVG")]
        plot: Option<PathBuf>,
    },
    /// Bag tools (see docs/bags.md).
    Bag {
        #[command(subcommand)]
        command: BagCommand,
    },
}

/// The arguments of `metro_ride fleet`.
#[derive(Debug, Args)]
pub struct FleetArgs {
    /// Zenoh endpoint to listen on for cars and routers (repeatable; default
    /// tcp/0.0.0.0:7447, tls/0.0.0.0:7447 with --keystore).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Zenoh router to join (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Serve the fleet page and JSON API on this address, e.g. 127.0.0.1:8080 (loopback only,
    /// unless --http-remote).
    #[arg(long, value_name = "ADDR")]
    pub http: Option<std::net::SocketAddr>,
    /// A name the page may be reached by (the HTTP Host header), besides IP addresses and
    /// localhost (repeatable); other names are refused (DNS rebinding).
    #[arg(long, value_name = "NAME")]
    pub http_host: Vec<String>,
    /// Allow --http on an address that is not loopback: plain HTTP with no authentication,
    /// readable by anyone who reaches it.
    #[arg(long, requires = "http")]
    pub http_remote: bool,
    /// Serve the fleet page and JSON API over HTTPS on this address (any, e.g. 0.0.0.0:8443):
    /// the keystore's centre certificate; only clients with the keystore's console
    /// certificate (fleet/console/) are served.
    #[arg(long, value_name = "ADDR", requires = "keystore")]
    pub https: Option<std::net::SocketAddr>,
    /// Record every sample received to this new rosbag2 MCAP bag directory.
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// Mutual TLS with this keystore's centre certificate (make_keystore.sh's directory,
    /// fleet/centre/) and access control: each car of the roster publishes under its own
    /// `metro/<line>/<car_id>/` only, nothing is sent to a car (docs/fleet.md, Security).
    #[arg(long, value_name = "DIR")]
    pub keystore: Option<PathBuf>,
    /// The admitted cars, `cars: [<line>/<car_id>, ...]` (default `<keystore>/fleet/roster.yaml`).
    #[arg(long, value_name = "FILE", requires = "keystore")]
    pub roster: Option<PathBuf>,
}

/// The arguments of `metro_ride synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    #[command(flatten)]
    pub common: Common,
    #[command(flatten)]
    pub speed: Speed,
    /// Length of the first (or only) stretch at --speed-kmh (s).
    #[arg(long, default_value_t = 600.0)]
    pub duration: f64,
    /// Further stretches, in order, each KMH:SECONDS at the same load (e.g. --then 45:120).
    #[arg(long, value_name = "KMH:SECONDS")]
    pub then: Vec<String>,
    /// Take the speed/load history from this bag's inputs instead (std_msgs/Float64 on
    /// --speed-topic, m/s, and --load-topic), cut into stretches of --segment seconds.
    #[arg(long, value_name = "BAG", conflicts_with_all = ["then", "speed_kmh", "speed_m_per_s"])]
    pub inputs_from: Option<PathBuf>,
    /// Stretch length for --inputs-from (s): each at the mean speed over it.
    #[arg(long, default_value_t = 10.0)]
    pub segment: f64,
    /// Speed topic of --inputs-from.
    #[arg(long, default_value = "/train/speed")]
    pub speed_topic: String,
    /// Load topic of --inputs-from.
    #[arg(long, default_value = "/train/load")]
    pub load_topic: String,
    /// IMU sample rate (Hz).
    #[arg(long, default_value_t = 200.0)]
    pub rate: f64,
    /// Rate of the /train/speed and /train/load messages (Hz).
    #[arg(long, default_value_t = 5.0)]
    pub input_rate: f64,
    /// The new bag directory to write.
    #[arg(long, value_name = "BAG")]
    pub out: PathBuf,
    /// Seed of the random stream: the same seed gives the same samples.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Make one wheel out of round: its number 1-8 (axle 1 left, axle 1 right, ..., axle 4 right).
    #[arg(long, value_name = "WHEEL")]
    pub defect_wheel: Option<usize>,
    /// The factor on that wheel's out-of-roundness (wheels.oor_m).
    #[arg(long, default_value_t = 4.0, requires = "defect_wheel")]
    pub defect_factor: f64,
    /// σ of the tyres' relative rolling-radius offsets Δr/r (the wheel angles' drift).
    #[arg(long, default_value_t = 0.004)]
    pub radius_spread: f64,
    /// Also write an IMU on each bogie (/ride/measured/bogie_front/imu and
    /// /ride/measured/bogie_rear/imu, sensor_msgs/msg/Imu at --rate, the floor IMU's stamps).
    #[arg(long)]
    pub bogie_imus: bool,
    /// Time of the first sample, header.stamp and log time (s since the Unix epoch); with
    /// --inputs-from, the bag's first input time.
    #[arg(long, default_value_t = 1_767_225_600.0)]
    pub start_time: f64,
}

/// The subcommands of `metro_ride bag`.
#[derive(Debug, Subcommand)]
pub enum BagCommand {
    /// Copy every readable message of a damaged or unfinished bag (e.g. after kill -9 or a
    /// full disk) into a new, finished bag that rosbags, `ros2 bag` and MCAP tools read; exit 1
    /// when the bag cannot be read or the copy cannot be written.
    Recover {
        /// The damaged bag directory (or .mcap file).
        #[arg(value_name = "DAMAGED")]
        damaged: PathBuf,
        /// The new bag directory (created; an existing one must be empty).
        #[arg(value_name = "OUT_DIR")]
        out_dir: PathBuf,
    },
}

fn parse_body(s: &str) -> Result<Body, String> {
    Body::from_key(s).ok_or_else(|| {
        let keys: Vec<&str> = Body::ALL.iter().map(|b| b.key()).collect();
        format!("unknown body {s:?}; one of {}", keys.join(", "))
    })
}

fn parse_motion(s: &str) -> Result<Motion, String> {
    Motion::from_key(s).ok_or_else(|| {
        let keys: Vec<&str> = Motion::ALL.iter().map(|m| m.key()).collect();
        format!("unknown axis {s:?}; one of {}", keys.join(", "))
    })
}
