//! The sites' revolutions joined into rows (one per revolution of the nominal wheel, every
//! channel of every site), with the model's pattern of each tyre at each row, both whitened.
//!
//! Whitening: a channel's y_ckm carry the track's broadband response as noise. Its level per
//! revolution is the median of the channel's |Y(δ)|²/M over the searched offsets divided by
//! ln 2 (the median of an exponential), so the few lines barely move it. Data and patterns are
//! divided by it, and the noise is then unit complex white in every channel.

use super::{ChannelLines, LineModel, TyreError, TyreSettings};
use crate::model::N_WHEEL;
use crate::orders::{fft_length, zoom, Revolution, CHANNELS, N_HARMONIC};
use crate::response::ImuSite;
use num_complex::Complex64;
use std::collections::{BTreeMap, HashMap};
use std::ops::Range;

/// Oversampling of the order grids: within half a bin the main lobe is down < 0.7 %.
pub const OVERSAMPLE: usize = 8;
/// Speed step at which the model's line responses are evaluated (m/s): 0.3 % of 15 m/s, well
/// inside the half-power width of the lightest-damped mode a line crosses.
pub const SPEED_STEP_M_PER_S: f64 = 0.05;

/// One IMU site and its kept revolutions.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteRevolutions {
    pub site: ImuSite,
    pub revolutions: Vec<Revolution>,
}

/// Rows of whitened data and patterns.
#[derive(Debug, Clone)]
pub struct Rows {
    /// The rows of each piece, consecutive and in revolution order.
    pub pieces: Vec<Range<usize>>,
    /// m of each row.
    pub index: Vec<u64>,
    /// data[c][h][row]: whitened y (zero where the channel is absent).
    pub data: Vec<[Vec<Complex64>; N_HARMONIC]>,
    /// pattern[c][h][row][p]: whitened ½·(tyre p's configured line) (zero where absent).
    pub pattern: Vec<[Vec<[Complex64; N_WHEEL]>; N_HARMONIC]>,
    /// FFT length shared by every piece's order spectra.
    pub fft_len: usize,
    longest: u64,
}

impl Rows {
    pub fn len(&self) -> usize {
        self.index.len()
    }

    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    pub fn pieces(&self) -> usize {
        self.pieces.len()
    }

    pub fn channels(&self) -> usize {
        self.data.len()
    }

    /// 1/M of the longest piece.
    pub fn resolution(&self) -> f64 {
        1.0 / self.longest.max(1) as f64
    }

    /// Joins the sites (channels in site order), evaluates the model at each row and whitens.
    pub fn join(
        sites: &[SiteRevolutions],
        load_at: &dyn Fn(f64) -> f64,
        model: &mut dyn LineModel,
        settings: &TyreSettings,
    ) -> Result<Rows, TyreError> {
        let channels = sites.len() * CHANNELS;
        let joined = join_sites(sites, channels);
        if joined.is_empty() {
            return Err(TyreError::NoRevolutions);
        }
        let mut cache: HashMap<(i64, u64), Vec<ChannelLines>> = HashMap::new();
        let zero = Complex64::new(0.0, 0.0);
        let n = joined.len();
        let mut rows = Rows {
            pieces: Vec::new(),
            index: Vec::with_capacity(n),
            data: (0..channels)
                .map(|_| std::array::from_fn(|_| vec![zero; n]))
                .collect(),
            pattern: (0..channels)
                .map(|_| std::array::from_fn(|_| vec![[zero; N_WHEEL]; n]))
                .collect(),
            fft_len: 0,
            longest: 0,
        };
        let mut piece_start: Option<(u32, usize, u64)> = None;
        for (row, (&(piece, index), r)) in joined.iter().enumerate() {
            match piece_start {
                Some((p, _, _)) if p == piece => {}
                _ => {
                    if let Some((_, start, first)) = piece_start {
                        rows.close_piece(start, row, first);
                    }
                    piece_start = Some((piece, row, index));
                }
            }
            rows.index.push(index);
            let speed_bin = (r.speed_m_per_s / SPEED_STEP_M_PER_S).round() as i64;
            let load = load_at(r.mid_time_s);
            let lines = match cache.get(&(speed_bin, load.to_bits())) {
                Some(l) => l,
                None => {
                    let l = model.channel_lines(speed_bin as f64 * SPEED_STEP_M_PER_S, load)?;
                    if l.len() != channels {
                        return Err(TyreError::Channels {
                            got: l.len(),
                            expected: channels,
                        });
                    }
                    cache.entry((speed_bin, load.to_bits())).or_insert(l)
                }
            };
            for (c, (value, line)) in r.values.iter().zip(lines).enumerate() {
                let Some(y) = value else { continue };
                for h in 0..N_HARMONIC {
                    rows.data[c][h][row] = y[h];
                    rows.pattern[c][h][row] = line[h].map(|x| 0.5 * x);
                }
            }
        }
        if let Some((_, start, first)) = piece_start {
            rows.close_piece(start, n, first);
        }
        rows.fft_len =
            fft_length(rows.longest, OVERSAMPLE).ok_or(TyreError::TooLong(rows.longest))?;
        rows.whiten(settings.max_offset);
        Ok(rows)
    }

    fn close_piece(&mut self, start: usize, end: usize, first: u64) {
        let last = self.index[end - 1];
        self.longest = self.longest.max(last - first + 1);
        self.pieces.push(start..end);
    }

    /// The `(m, value)` sequence of one piece.
    pub fn sequence(
        &self,
        piece: usize,
        value: impl Fn(usize) -> Complex64,
    ) -> Vec<(u64, Complex64)> {
        self.pieces[piece]
            .clone()
            .map(|row| (self.index[row], value(row)))
            .collect()
    }

    fn whiten(&mut self, max_offset: f64) {
        for c in 0..self.channels() {
            for h in 0..N_HARMONIC {
                let level = self.noise_level(c, h, max_offset);
                let scale = if level > 0.0 { 1.0 / level.sqrt() } else { 1.0 };
                self.data[c][h].iter_mut().for_each(|y| *y *= scale);
                for g in &mut self.pattern[c][h] {
                    *g = g.map(|x| x * scale);
                }
            }
        }
    }

    /// The noise's E|y|² per revolution of channel c at harmonic h.
    fn noise_level(&self, c: usize, h: usize, max_offset: f64) -> f64 {
        let mut levels = Vec::new();
        for piece in 0..self.pieces() {
            let present = self.pieces[piece]
                .clone()
                .filter(|&row| self.pattern[c][h][row].iter().any(|g| g.norm_sqr() > 0.0))
                .count();
            if present == 0 {
                continue;
            }
            let seq = self.sequence(piece, |row| self.data[c][h][row]);
            if let Some(z) = zoom(&seq, max_offset, self.fft_len) {
                levels.extend(z.values.iter().map(|v| v.norm_sqr() / present as f64));
            }
        }
        if levels.is_empty() {
            return 0.0;
        }
        let mid = levels.len() / 2;
        let (_, median, _) = levels.select_nth_unstable_by(mid, f64::total_cmp);
        *median / std::f64::consts::LN_2
    }
}

/// One revolution's joined channels.
struct Joined {
    mid_time_s: f64,
    speed_m_per_s: f64,
    values: Vec<Option<[Complex64; N_HARMONIC]>>,
}

/// Every revolution any site counted, keyed by (piece, m), channels in site order.
fn join_sites(sites: &[SiteRevolutions], channels: usize) -> BTreeMap<(u32, u64), Joined> {
    let mut joined: BTreeMap<(u32, u64), Joined> = BTreeMap::new();
    let mut offset = 0;
    for site in sites {
        for r in &site.revolutions {
            let entry = joined.entry((r.piece, r.index)).or_insert_with(|| Joined {
                mid_time_s: r.mid_time_s,
                speed_m_per_s: r.speed_m_per_s,
                values: vec![None; channels],
            });
            entry.values[offset..offset + CHANNELS].copy_from_slice(&r.values);
        }
        offset += CHANNELS;
    }
    joined
}
