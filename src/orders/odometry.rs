//! The distance the car has run, from its sampled speed: the one reading of a speed feed that
//! the wheel angles of a synthetic record and the order tracker both use.
//!
//! A speed message is a sample of a continuous speed, so between two samples the speed is
//! taken as the straight line between them and the distance is its exact integral (the
//! trapezoid). docs/tyres.md gives the reason: holding the last value instead lags a car that
//! accelerates at a by a·T/2 in speed, a relative error in the wheel's order of a·T/(2v)
//! (1 % at 1 m/s², a 5 Hz feed and 10 m/s), ten times the tyres' radius spread.

/// One speed sample: its time (s) and the speed (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedSample {
    pub time_s: f64,
    pub speed_m_per_s: f64,
}

impl SpeedSample {
    /// The distance run from `self` to time `t_s` on the straight line to `next` (m); `t_s`
    /// between the two times (outside them the line is extended).
    pub fn distance_to(self, next: SpeedSample, t_s: f64) -> f64 {
        let span = next.time_s - self.time_s;
        let tau = t_s - self.time_s;
        if !(span > 0.0) {
            return self.speed_m_per_s * tau;
        }
        let slope = (next.speed_m_per_s - self.speed_m_per_s) / span;
        self.speed_m_per_s * tau + 0.5 * slope * tau * tau
    }
}

/// A whole speed series with the distance at each sample, for a record made from it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedTrace {
    samples: Vec<SpeedSample>,
    /// Distance run at each sample from the first (m).
    distance_m: Vec<f64>,
}

impl SpeedTrace {
    /// The trace of `samples`, in time order (a sample not after its predecessor is left out:
    /// it adds no length).
    pub fn new(samples: impl IntoIterator<Item = SpeedSample>) -> SpeedTrace {
        let mut trace = SpeedTrace {
            samples: Vec::new(),
            distance_m: Vec::new(),
        };
        for s in samples {
            match trace.samples.last().copied() {
                None => {
                    trace.samples.push(s);
                    trace.distance_m.push(0.0);
                }
                Some(last) if s.time_s > last.time_s => {
                    let d = trace.distance_m[trace.distance_m.len() - 1];
                    trace.distance_m.push(d + last.distance_to(s, s.time_s));
                    trace.samples.push(s);
                }
                Some(_) => {}
            }
        }
        trace
    }

    pub fn samples(&self) -> &[SpeedSample] {
        &self.samples
    }

    /// The distance run from the first sample to `t_s` (m): before the first sample the first
    /// speed extended back, after the last the last speed held.
    pub fn distance_m(&self, t_s: f64) -> f64 {
        let Some(&first) = self.samples.first() else {
            return 0.0;
        };
        let i = self.samples.partition_point(|s| s.time_s <= t_s);
        if i == 0 {
            return first.speed_m_per_s * (t_s - first.time_s);
        }
        let a = self.samples[i - 1];
        match self.samples.get(i) {
            Some(&b) => self.distance_m[i - 1] + a.distance_to(b, t_s),
            None => self.distance_m[i - 1] + a.speed_m_per_s * (t_s - a.time_s),
        }
    }

    /// The speed at `t_s` on the same lines (m/s).
    pub fn speed_m_per_s(&self, t_s: f64) -> f64 {
        let Some(&first) = self.samples.first() else {
            return 0.0;
        };
        let i = self.samples.partition_point(|s| s.time_s <= t_s);
        if i == 0 {
            return first.speed_m_per_s;
        }
        let a = self.samples[i - 1];
        match self.samples.get(i) {
            Some(&b) => {
                let u = (t_s - a.time_s) / (b.time_s - a.time_s);
                a.speed_m_per_s + u * (b.speed_m_per_s - a.speed_m_per_s)
            }
            None => a.speed_m_per_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(time_s: f64, speed_m_per_s: f64) -> SpeedSample {
        SpeedSample {
            time_s,
            speed_m_per_s,
        }
    }

    #[test]
    fn a_constant_acceleration_is_integrated_exactly() {
        // v = 2 + 0.5 t sampled at 5 Hz: x(t) = 2t + t²/4 exactly, between samples too.
        let trace = SpeedTrace::new((0..=50).map(|i| s(0.2 * i as f64, 2.0 + 0.1 * i as f64)));
        for t in [0.0, 0.13, 3.3, 7.77, 10.0] {
            let exact = 2.0 * t + 0.25 * t * t;
            assert!((trace.distance_m(t) - exact).abs() < 1e-12, "t = {t}");
        }
        assert!((trace.speed_m_per_s(3.3) - 3.65).abs() < 1e-12);
        // After the last sample the last speed holds (7 m/s), before the first the first.
        assert!((trace.distance_m(11.0) - (45.0 + 7.0)).abs() < 1e-9);
        assert!((trace.distance_m(-1.0) + 2.0).abs() < 1e-12);
    }

    #[test]
    fn samples_out_of_order_add_no_length() {
        let trace = SpeedTrace::new([
            s(0.0, 1.0),
            s(1.0, 1.0),
            s(0.5, 9.0),
            s(1.0, 9.0),
            s(2.0, 1.0),
        ]);
        assert_eq!(trace.samples().len(), 3);
        assert!((trace.distance_m(2.0) - 2.0).abs() < 1e-12);
    }
}
