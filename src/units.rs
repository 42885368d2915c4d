//! Unit conversions at the human edges.
//!
//! Everything inside the library is SI: speeds in m/s, frequencies in Hz, accelerations in
//! m/s² and rad/s². km/h appears only where people read or type speeds: the command line
//! (`--speed-kmh`, the tables), the node's readable console line, the round km/h defaults of
//! the speed advice, and the study's speed axis. Those places convert with the one factor
//! here.

/// km/h per m/s: `speed_kmh = speed_m_per_s * KMH_PER_M_PER_S`.
pub const KMH_PER_M_PER_S: f64 = 3.6;
