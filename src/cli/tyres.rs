//! `metro_ride tyres BAG`: which tyre, offline. The bag's IMU topics (every one of the model's
//! sites the bag holds, or `--imu-topics`), its speed and its load go through the order
//! tracker and the per-tyre estimate (`crate::tyres`, docs/tyres.md). IMU samples are placed
//! by their header stamps, speed and load by their log times (a car's recorder writes both on
//! one clock). Printed as a table or as JSON; `--plot` draws the harmonic-1 order spectrum of
//! the first site's vertical channel with each line found marked by its tyres.

use std::path::Path;

use super::{load_config, print, usage, CliError};
use crate::bag::read::BagReader;
use crate::bag::BagError;
use crate::engine::measured::model_channels;
use crate::evaluate::Evaluator;
use crate::msg::{from_cdr, Float64, Imu, RosMessage};
use crate::node_config::parameters::imu_topic;
use crate::orders::{fft_length, zoom, OrderTracker, SpeedSample};
use crate::plot::{line_plot, Figure, Markers, Series};
use crate::response::ImuSite;
use crate::tyres::{estimate, SiteRevolutions, TyreReport, TyreSettings};
use crate::units::KMH_PER_M_PER_S;

/// What `tyres` reads and how it prints.
pub struct TyresArgs<'a> {
    pub bag: &'a Path,
    pub config: Option<&'a Path>,
    /// The IMU topics to use; empty: every site topic the bag holds.
    pub imu_topics: &'a [String],
    pub speed_topic: &'a str,
    pub load_topic: &'a str,
    pub span_s: f64,
    pub min_speed_kmh: f64,
    pub json: bool,
    pub plot: Option<&'a Path>,
}

/// The JSON output: the sites used and the estimate.
#[derive(serde::Serialize)]
struct Output<'a> {
    sites: Vec<&'static str>,
    #[serde(flatten)]
    report: &'a TyreReport,
}

pub fn run(args: &TyresArgs<'_>) -> Result<(), CliError> {
    if !(args.span_s > 0.0 && args.span_s.is_finite()) {
        return Err(usage(format!(
            "--span {}: must be a positive number of seconds",
            args.span_s
        )));
    }
    if !(args.min_speed_kmh > 0.0 && args.min_speed_kmh.is_finite()) {
        return Err(usage(format!(
            "--min-speed-kmh {}: must be a positive speed",
            args.min_speed_kmh
        )));
    }
    let mut evaluator = Evaluator::new(load_config(args.config)?)?;
    let settings = TyreSettings::for_model(&evaluator);
    let reader = BagReader::open(args.bag)?;
    let sites = sites_of(&reader, args)?;
    let tracker_config = settings.tracker(args.span_s, args.min_speed_kmh / KMH_PER_M_PER_S);
    let mut tracker = OrderTracker::new(tracker_config, sites.len());
    let mut loads: Vec<(f64, f64)> = Vec::new();
    let mut damage = None;
    for item in reader.into_messages() {
        let msg = match item {
            Ok(m) => m,
            Err(BagError::Damaged { damage: d, .. }) => {
                damage = Some(d);
                break;
            }
            Err(e) => return Err(e.into()),
        };
        let topic = msg.channel.topic.as_str();
        let log_s = msg.log_time_ns as f64 * 1e-9;
        if let Some(k) = sites.iter().position(|&s| imu_topic(s) == topic) {
            let Ok(imu) = from_cdr::<Imu>(&msg.data) else {
                continue;
            };
            let stamp_s = imu.header.stamp.to_nanos() as f64 * 1e-9;
            tracker.push_imu(k, stamp_s, model_channels(&imu));
        } else if topic == args.speed_topic {
            if let Ok(v) = from_cdr::<Float64>(&msg.data) {
                tracker.push_speed(SpeedSample {
                    time_s: log_s,
                    speed_m_per_s: v.data,
                });
            }
        } else if topic == args.load_topic {
            if let Ok(v) = from_cdr::<Float64>(&msg.data) {
                if loads.last().is_none_or(|&(_, l)| l != v.data) {
                    loads.push((log_s, v.data));
                }
            }
        }
    }
    if let Some(d) = damage {
        eprintln!(
            "warning: {}: damaged at {d}; the messages before it are used",
            args.bag.display()
        );
    }
    let revolutions: Vec<SiteRevolutions> = sites
        .iter()
        .enumerate()
        .map(|(k, &site)| SiteRevolutions {
            site,
            revolutions: tracker.revolutions(k).cloned().collect(),
        })
        .collect();
    let Some(&(_, first_load)) = loads.first() else {
        return Err(usage(format!(
            "{}: no message on {}",
            args.bag.display(),
            args.load_topic
        )));
    };
    let load_at = |t: f64| load_at(&loads, t, first_load);
    let report = estimate(&revolutions, &load_at, &mut evaluator, &settings)
        .map_err(|e| usage(format!("{}: {e}", args.bag.display())))?;
    if let Some(path) = args.plot {
        plot(path, &revolutions[0], &report, settings.max_offset)?;
    }
    let names: Vec<&'static str> = sites.iter().map(|s| s.name()).collect();
    if args.json {
        print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&Output {
                sites: names,
                report: &report
            })?
        ));
    } else {
        print(&table(&report, &names));
    }
    Ok(())
}

/// The sites to track: the asked topics (each one of the model's sites and in the bag, as
/// `sensor_msgs/msg/Imu`), or every site topic the bag holds; speed and load must be Float64.
fn sites_of(reader: &BagReader, args: &TyresArgs<'_>) -> Result<Vec<ImuSite>, CliError> {
    let channels = reader.channels();
    let find = |topic: &str| channels.iter().find(|c| c.topic == topic);
    for topic in [args.speed_topic, args.load_topic] {
        let Some(c) = find(topic) else {
            return Err(usage(format!("{}: no topic {topic}", args.bag.display())));
        };
        if c.schema_name != Float64::TYPE_NAME {
            return Err(usage(format!(
                "{topic}: is {}, not {}",
                c.schema_name,
                Float64::TYPE_NAME
            )));
        }
    }
    let wanted: Vec<ImuSite> = if args.imu_topics.is_empty() {
        ImuSite::ALL
            .into_iter()
            .filter(|&s| find(imu_topic(s)).is_some())
            .collect()
    } else {
        args.imu_topics
            .iter()
            .map(|t| {
                ImuSite::ALL
                    .into_iter()
                    .find(|&s| imu_topic(s) == t)
                    .ok_or_else(|| {
                        let known: Vec<_> = ImuSite::ALL.iter().map(|&s| imu_topic(s)).collect();
                        usage(format!(
                            "--imu-topics {t}: not an IMU site of the model ({})",
                            known.join(", ")
                        ))
                    })
            })
            .collect::<Result<_, _>>()?
    };
    if wanted.is_empty() {
        return Err(usage(format!(
            "{}: no IMU topic of the model's sites",
            args.bag.display()
        )));
    }
    for &s in &wanted {
        let topic = imu_topic(s);
        match find(topic) {
            None => return Err(usage(format!("{}: no topic {topic}", args.bag.display()))),
            Some(c) if c.schema_name != Imu::TYPE_NAME => {
                return Err(usage(format!(
                    "{topic}: is {}, not {}",
                    c.schema_name,
                    Imu::TYPE_NAME
                )))
            }
            Some(_) => {}
        }
    }
    Ok(wanted)
}

/// The load in force at `t_s`: the last change at or before it (`first` before any).
fn load_at(loads: &[(f64, f64)], t_s: f64, first: f64) -> f64 {
    let i = loads.partition_point(|&(t, _)| t <= t_s);
    if i == 0 {
        return first;
    }
    loads.get(i - 1).map_or(first, |&(_, l)| l)
}

fn mm(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{:+.3}", x * 1e3))
}

fn ratio(v: Option<f64>, s: Option<f64>) -> String {
    match (v, s) {
        (Some(v), Some(s)) => format!("{v:.2} ± {s:.2}"),
        _ => "-".into(),
    }
}

fn table(report: &TyreReport, sites: &[&str]) -> String {
    let mut out = format!(
        "{} revolutions in {} piece(s), order resolution {:.1e}, IMUs: {}\n\n",
        report.revolutions,
        report.pieces,
        report.resolution,
        sites.join(", ")
    );
    out +=
        "tyre            line  radius - mean (mm)   out of round (h2)  h1 (with unbalance)  flag\n";
    for t in &report.tyres {
        out += &format!(
            "{:<15} {:>4}  {:>8} ± {:<9} {:<18} {:<20} {}\n",
            t.position,
            t.line.map_or("-".into(), |l| l.to_string()),
            mm(t.relative_radius_m),
            t.relative_radius_sigma_m
                .map_or("-".into(), |s| format!("{:.3}", s * 1e3)),
            ratio(t.ratio[1], t.ratio_sigma[1]),
            ratio(t.ratio[0], t.ratio_sigma[0]),
            if t.flagged { "OUT OF ROUND" } else { "" }
        );
    }
    out += "\nline  order - 1    statistic  tyres (separable)  best alone (margin)\n";
    for (l, line) in report.lines.iter().enumerate() {
        let tyres: Vec<&str> = line
            .tyres
            .iter()
            .map(|&p| report.tyres[p].position.as_str())
            .collect();
        out += &format!(
            "{l:>4}  {:+.6}  {:>9.0}  {} ({})  {} ({:.0})\n",
            line.order_offset,
            line.statistic,
            if tyres.is_empty() {
                "none".into()
            } else {
                tyres.join(", ")
            },
            if line.separable { "yes" } else { "no" },
            report.tyres[line.best_tyre].position,
            line.margin
        );
    }
    out += &match report.worst_tyre {
        Some(p) => format!("\nmost out of round: {}\n", report.tyres[p].position),
        None => "\nno tyre seen\n".into(),
    };
    out
}

/// The harmonic-1 order spectrum of the site's vertical channel (amplitude, m/s²) over its
/// longest piece, with the lines marked.
fn plot(
    path: &Path,
    site: &SiteRevolutions,
    report: &TyreReport,
    max_offset: f64,
) -> Result<(), CliError> {
    let mut pieces: Vec<Vec<(u64, num_complex::Complex64)>> = Vec::new();
    let mut last_piece = None;
    for r in &site.revolutions {
        if last_piece != Some(r.piece) {
            pieces.push(Vec::new());
            last_piece = Some(r.piece);
        }
        if let (Some(v), Some(p)) = (r.values[0], pieces.last_mut()) {
            p.push((r.index, v[0]));
        }
    }
    let Some(longest) = pieces.into_iter().max_by_key(|p| p.len()) else {
        return Ok(());
    };
    let (first, last) = match (longest.first(), longest.last()) {
        (Some(a), Some(b)) => (a.0, b.0),
        _ => return Ok(()),
    };
    let n = fft_length(last - first + 1, 8)
        .ok_or_else(|| usage("--plot: the run is too long to plot"))?;
    let Some(z) = zoom(&longest, max_offset, n) else {
        return Ok(());
    };
    let scale = 2.0 / longest.len() as f64;
    let x: Vec<f64> = (0..z.values.len()).map(|j| 1.0 + z.offset(j)).collect();
    let y: Vec<f64> = z.values.iter().map(|v| v.norm() * scale).collect();
    let markers: Vec<Markers> = report
        .lines
        .iter()
        .filter(|l| !l.tyres.is_empty())
        .map(|l| Markers {
            name: l
                .tyres
                .iter()
                .map(|&p| report.tyres[p].position.clone())
                .collect::<Vec<_>>()
                .join(", "),
            points: z
                .bin(l.order_offset)
                .map(|j| vec![(x[j], y[j])])
                .unwrap_or_default(),
        })
        .collect();
    line_plot(
        path,
        &Figure {
            title: "Harmonic-1 order spectrum, vertical channel, with the tyres' lines",
            x_label: "order of the nominal wheel",
            y_label: "amplitude (m/s²)",
            log_x: false,
            log_y: true,
        },
        &[Series {
            name: "vertical".into(),
            x: &x,
            y: &y,
        }],
        &markers,
    )?;
    Ok(())
}
