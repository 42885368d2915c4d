//! `metro_ride frf`: transfer-function magnitudes |H(f)| of DOFs or car-floor points to a road
//! input (displacement per unit road displacement, m/m and rad/m for angles), as CSV or JSON
//! on stdout and optionally a log-log SVG figure.

use std::path::Path;

use num_complex::Complex64;

use super::args::{Common, DataFormat};
use super::{columns_csv, evaluator, print, usage, CliError};
use crate::limits::show_number;
use crate::model::{car_floor_point, dof_output, Dof, DofVector, Side, Wheel, N_WHEEL};
use crate::plot::{line_plot, Figure, Series};

/// A named displacement output.
pub struct NamedOutput {
    name: String,
    vector: DofVector,
}

/// The outputs of `--dof` and `--point`.
pub fn outputs(dofs: &[String], points: &[String]) -> Result<Vec<NamedOutput>, CliError> {
    let mut out = Vec::new();
    for name in dofs.iter().filter(|s| !s.trim().is_empty()) {
        let dof = Dof::from_symbol(name).ok_or_else(|| {
            usage(format!(
                "--dof: unknown DOF `{name}` (known: {})",
                Dof::all().map(|d| d.symbol()).join(", ")
            ))
        })?;
        out.push(NamedOutput {
            name: dof.symbol(),
            vector: dof_output(dof),
        });
    }
    for p in points {
        let xy: Vec<f64> = p
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| usage(format!("--point: `{p}` is not X,Y in metres")))?;
        match xy[..] {
            [x, y] => {
                let on_floor = |field: &str, v: f64, range: crate::limits::Range| {
                    range.check(field, v).map_err(|e| usage(e.to_string()))
                };
                on_floor("--point X", x, crate::limits::FLOOR_X_M)?;
                on_floor("--point Y", y, crate::limits::FLOOR_Y_M)?;
                out.push(NamedOutput {
                    name: format!("floor({x},{y})"),
                    vector: car_floor_point(x, y),
                })
            }
            _ => return Err(usage(format!("--point: `{p}` is not X,Y in metres"))),
        }
    }
    if out.is_empty() {
        return Err(usage("--dof / --point: nothing to compute"));
    }
    Ok(out)
}

/// The frequencies (Hz) and the road input of `metro_ride frf`.
pub struct FrfRequest {
    pub from: f64,
    pub to: f64,
    pub step: f64,
    /// The road displacement at each wheel (`Wheel::index` order).
    pub input: [f64; N_WHEEL],
}

/// The road input vector of `--input`: identical, roll, or one wheel.
pub fn parse_input(text: &str) -> Result<[f64; N_WHEEL], CliError> {
    let mut u = [0.0; N_WHEEL];
    match text {
        "identical" => u = [1.0; N_WHEEL],
        "roll" => {
            for w in Wheel::all() {
                u[w.index()] = if w.side == Side::Left { 1.0 } else { -1.0 };
            }
        }
        other => {
            let w = Wheel::all()
                .into_iter()
                .find(|w| {
                    w.to_string()
                        .replace(' ', "")
                        .eq_ignore_ascii_case(&other.replace('_', ""))
                })
                .ok_or_else(|| {
                    usage(format!(
                        "--input: `{other}` is not identical, roll or a wheel like axle1_left"
                    ))
                })?;
            u[w.index()] = 1.0;
        }
    }
    Ok(u)
}

fn frequencies(from: f64, to: f64, step: f64) -> Result<Vec<f64>, CliError> {
    if !(from > 0.0 && to > from && step > 0.0 && from.is_finite() && to.is_finite()) {
        return Err(usage(format!(
            "--from/--to/--step: need 0 < from < to and step > 0, got {}, {}, {}",
            show_number(from),
            show_number(to),
            show_number(step)
        )));
    }
    let range = crate::limits::FRF_FREQUENCY_HZ;
    for (field, v) in [("--from", from), ("--to", to)] {
        range.check(field, v).map_err(|e| usage(e.to_string()))?;
    }
    let points = (to - from) / step + 1.0;
    let max = crate::limits::MAX_FRF_POINTS;
    if points > max as f64 {
        return Err(usage(format!(
            "--step {}: {} frequencies from {} to {} Hz; at most {max}",
            show_number(step),
            show_number(points.round()),
            show_number(from),
            show_number(to)
        )));
    }
    let n = ((to - from) / step).round() as usize + 1;
    Ok((0..n)
        .map(|i| from + i as f64 * step)
        .filter(|f| *f <= to + 1e-9)
        .collect())
}

/// Runs `metro_ride frf`.
pub fn run(
    common: &Common,
    outputs: &[NamedOutput],
    request: &FrfRequest,
    format: DataFormat,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let freqs = frequencies(request.from, request.to, request.step)?;
    let mut e = evaluator(common)?;
    let modal = &e.response_model(common.load)?.modal;
    let magnitudes: Vec<Vec<f64>> = outputs
        .iter()
        .map(|o| {
            let out = modal.output(&o.vector);
            freqs
                .iter()
                .map(|&f| {
                    let h = modal.road_frf(&out, f);
                    (0..N_WHEEL)
                        .map(|j| h[j] * request.input[j])
                        .sum::<Complex64>()
                        .norm()
                })
                .collect()
        })
        .collect();
    let names: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
    print(&match format {
        DataFormat::Csv => columns_csv("freq_hz", &freqs, &names, &magnitudes),
        DataFormat::Json => {
            serde_json::to_string(&serde_json::json!({
                "load_fraction": common.load,
                "unit": "m/m for displacements, rad/m for angles",
                "freq_hz": freqs,
                "magnitude": names.iter().zip(&magnitudes).map(|(n, m)| (n.to_string(), m)).collect::<std::collections::BTreeMap<_, _>>(),
            }))? + "\n"
        }
    });
    if let Some(path) = plot {
        let series: Vec<Series<'_>> = names
            .iter()
            .zip(&magnitudes)
            .map(|(n, m)| Series {
                name: format!("|{n}/z_o|"),
                x: &freqs,
                y: m,
            })
            .collect();
        let figure = Figure {
            title: "Transmissibility to road input (MR-73 model)",
            x_label: "frequency (Hz)",
            y_label: "|H| (m/m; rad/m for angles)",
            log_x: true,
            log_y: true,
        };
        line_plot(path, &figure, &series, &[])?;
    }
    Ok(())
}
