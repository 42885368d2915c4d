//! Keeps RustDDS off a participant id whose user-traffic port another process holds.
//!
//! Why: RustDDS (0.15) takes the lowest participant id p whose SPDP unicast port
//! 7410 + 250·domain + 2p it can bind, then the user-traffic port 7411 + 250·domain + 2p,
//! falling back to an ephemeral port when that one is taken. But its SEDP announcements of
//! every writer and reader still name 7411 + 250·domain + 2p (`DiscoveredWriterData::new`
//! computes the port from the id), so peers send their acknowledgements there, to a port the
//! node does not own: a Fast DDS or Cyclone reader matches the node's writers and receives
//! nothing. Participants that start together (a launch file, a test) can take the user port
//! between RustDDS's two binds.
//!
//! How it fits: [`Discovery::participant`](crate::dds::discovery::Discovery::participant)
//! holds a [`PortGuard`] while RustDDS builds the participant. The guard binds the SPDP port of every id whose user port is taken,
//! so RustDDS's scan skips those ids and stops at the first id with both ports free, and it
//! releases them once the participant exists. A race with a process binding in between is
//! still possible, but the window shrinks from "while the peers start" to microseconds.

use std::net::{Ipv4Addr, UdpSocket};

/// Participant ids RustDDS scans (DDSI-RTPS 2.5 §9.6.2.3 allows 0..120).
const MAX_PARTICIPANT_ID: u16 = 120;

/// The RTPS well-known unicast ports of a participant: (SPDP, user traffic). `None` when they
/// do not fit in 16 bits (high domains with high ids).
pub fn well_known_ports(domain_id: u16, participant_id: u16) -> Option<(u16, u16)> {
    let spdp = 7400 + 250 * u32::from(domain_id) + 10 + 2 * u32::from(participant_id);
    let spdp = u16::try_from(spdp).ok()?;
    Some((spdp, spdp.checked_add(1)?))
}

/// The SPDP ports held back from RustDDS while it builds a participant.
#[derive(Debug)]
pub struct PortGuard {
    /// Never read: the sockets only hold their ports, and dropping the guard closes them.
    _held: Vec<UdpSocket>,
}

impl PortGuard {
    /// Holds the SPDP port of each id below the first one whose SPDP and user-traffic ports are
    /// both free, when that id's user port is taken (an id whose SPDP port is taken RustDDS
    /// skips by itself).
    pub fn reserve(domain_id: u16) -> PortGuard {
        let mut held = Vec::new();
        for id in 0..MAX_PARTICIPANT_ID {
            let Some((spdp_port, user_port)) = well_known_ports(domain_id, id) else {
                break;
            };
            let Ok(spdp) = bind(spdp_port) else {
                continue;
            };
            if bind(user_port).is_ok() {
                // Both free (the probes close at once): RustDDS will take this id.
                break;
            }
            held.push(spdp);
        }
        PortGuard { _held: held }
    }
}

/// Binds the port on every interface, as RustDDS's unicast listeners do.
fn bind(port: u16) -> std::io::Result<UdpSocket> {
    UdpSocket::bind((Ipv4Addr::UNSPECIFIED, port))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ports_follow_the_rtps_formula_and_refuse_overflow() {
        assert_eq!(well_known_ports(0, 0), Some((7410, 7411)));
        assert_eq!(well_known_ports(27, 1), Some((14162, 14163)));
        // 7400 + 250·232 + 10 + 2·119 = 65648 does not fit.
        assert_eq!(well_known_ports(232, 119), None);
        assert!(well_known_ports(232, 0).is_some());
    }

    #[test]
    fn an_id_whose_user_port_is_taken_is_held_back_until_the_guard_goes() {
        // Domain 230's ports (64910..) lie above the ephemeral range: no other test uses them.
        let domain = 230;
        let (spdp0, user0) = well_known_ports(domain, 0).unwrap();
        let _other_process = bind(user0).unwrap();
        let guard = PortGuard::reserve(domain);
        assert_eq!(guard._held.len(), 1);
        assert!(bind(spdp0).is_err(), "id 0's SPDP port is held");
        // RustDDS's scan then stops at id 1, whose two ports are free.
        let (spdp1, user1) = well_known_ports(domain, 1).unwrap();
        assert!(
            bind(spdp1).is_ok() && bind(user1).is_ok(),
            "id 1 is left free"
        );
        drop(guard);
        assert!(bind(spdp0).is_ok(), "and released with the guard");
    }
}
