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
//! releases them once the participant exists. A race remains: a process that is exiting
//! (the previous test's peer, a node being restarted) frees its SPDP port before its user
//! port, so RustDDS can take an id the guard saw as busy and then find its user port still
//! held. [`owns_udp_port`] detects that after the build, and the participant is built again
//! (`Discovery::participant` in the discovery module).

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

/// Whether this process holds a UDP socket bound to `port` (IPv4 or IPv6), read from
/// `/proc/self/net/udp{,6}` and the socket inodes of `/proc/self/fd`. `None` when `/proc` cannot
/// tell (not Linux, or not mounted): the caller then trusts RustDDS's choice.
pub fn owns_udp_port(port: u16) -> Option<bool> {
    let bound: Vec<u64> = ["/proc/self/net/udp", "/proc/self/net/udp6"]
        .iter()
        .filter_map(|table| std::fs::read_to_string(table).ok())
        .flat_map(|text| socket_inodes_on_port(&text, port))
        .collect();
    let ours = std::fs::read_dir("/proc/self/fd").ok()?;
    let owned = ours.filter_map(Result::ok).any(|fd| {
        std::fs::read_link(fd.path()).is_ok_and(|target| {
            let target = target.to_string_lossy();
            socket_inode(&target).is_some_and(|inode| bound.contains(&inode))
        })
    });
    Some(owned)
}

/// The inodes of the sockets whose local port is `port` in a `/proc/net/udp` table (columns:
/// `sl local_address rem_address st tx_queue:rx_queue tr:tm->when retrnsmt uid timeout inode`,
/// the local address as `HEXADDR:HEXPORT`).
fn socket_inodes_on_port(table: &str, port: u16) -> Vec<u64> {
    table
        .lines()
        .skip(1)
        .filter_map(|line| {
            let columns: Vec<&str> = line.split_whitespace().collect();
            let local_port = columns.get(1)?.rsplit_once(':')?.1;
            let matches = u16::from_str_radix(local_port, 16).ok()? == port;
            matches.then(|| columns.get(9)?.parse().ok()).flatten()
        })
        .collect()
}

/// The inode of a `/proc/self/fd` link target `socket:[inode]`.
fn socket_inode(link_target: &str) -> Option<u64> {
    link_target
        .strip_prefix("socket:[")?
        .strip_suffix(']')?
        .parse()
        .ok()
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

    #[test]
    fn a_port_is_ours_only_while_this_process_holds_it() {
        // Domain 231's ports lie above the ephemeral range too, and no other test uses them.
        let (spdp, _) = well_known_ports(231, 0).unwrap();
        assert_eq!(owns_udp_port(spdp), Some(false));
        let socket = bind(spdp).unwrap();
        assert_eq!(owns_udp_port(spdp), Some(true));
        drop(socket);
        assert_eq!(owns_udp_port(spdp), Some(false));
    }

    #[test]
    fn the_proc_table_is_read_by_its_columns() {
        let table = "  sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode ref pointer drops\n\
            \x20 1: 00000000:3753 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 4242 2 0000000000000000 0\n\
            \x20 2: 0100007F:3752 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 777 2 0000000000000000 0\n";
        assert_eq!(socket_inodes_on_port(table, 0x3753), vec![4242]);
        assert_eq!(socket_inodes_on_port(table, 14162), vec![777]);
        assert!(socket_inodes_on_port(table, 14164).is_empty());
        assert_eq!(socket_inode("socket:[4242]"), Some(4242));
        assert_eq!(socket_inode("pipe:[4242]"), None);
    }
}
