//! Mutual TLS on the fleet link: where the certificates of a car, of the control centre and of
//! a read-only console live in a keystore, and how they enter a Zenoh configuration.
//!
//! How it fits: `launch_scripts/make_keystore.sh` writes the keystore's `fleet/` part beside
//! the SROS2 enclaves; a car ([`super::session`]) and the centre ([`super::centre`]) take the
//! keystore directory, check their files with [`Identity::check`] and put them into their
//! Zenoh configuration with [`Identity::zenoh_entries`]. [`super::acl`] grants each certificate's
//! common name what it may do. With a keystore every endpoint is `tls/`: a `tcp/` endpoint
//! beside it would be an open door, so it is refused, never used (docs/fleet.md, "Security").

use std::fmt;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::keys::Car;
use crate::limits::read::read_text;

/// The endpoint prefix of the TLS transport.
pub const TLS_TRANSPORT: &str = "tls/";

/// The common name of a control centre's certificate (a router; centres may join each other).
pub const CENTRE_COMMON_NAME: &str = "metro-fleet-centre";

/// The common name of a console's certificate: it may read the fleet, never publish.
pub const CONSOLE_COMMON_NAME: &str = "metro-fleet-console";

/// Size cap of one PEM file (a certificate or key is about 1 KB).
const MAX_PEM_BYTES: u64 = 64 << 10;

/// Whose certificate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Role {
    /// A car: its certificate's common name is its key prefix, `metro/<line>/<car_id>`.
    Car(Car),
    /// The control centre's router.
    Centre,
    /// A console that reads the fleet.
    Console,
}

impl Role {
    /// The common name its certificate carries (what the access-control rules match).
    pub fn common_name(&self) -> String {
        match self {
            Role::Car(car) => car_common_name(car),
            Role::Centre => CENTRE_COMMON_NAME.to_string(),
            Role::Console => CONSOLE_COMMON_NAME.to_string(),
        }
    }

    /// Its directory under `<keystore>/fleet/`.
    fn directory(&self) -> PathBuf {
        match self {
            Role::Car(car) => Path::new("cars")
                .join(car.line.as_str())
                .join(car.car_id.as_str()),
            Role::Centre => PathBuf::from("centre"),
            Role::Console => PathBuf::from("console"),
        }
    }
}

/// A car's common name: `metro/<line>/<car_id>`, the prefix of every key it may publish.
pub fn car_common_name(car: &Car) -> String {
    format!("metro/{}/{}", car.line, car.car_id)
}

/// A file of the keystore that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("fleet TLS: {path}: {reason}")]
pub struct TlsError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub reason: String,
}

/// What a PEM file must hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pem {
    Certificate,
    PrivateKey,
}

impl fmt::Display for Pem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Pem::Certificate => "PEM certificate",
            Pem::PrivateKey => "PEM private key",
        })
    }
}

impl Pem {
    fn found_in(self, text: &str) -> bool {
        match self {
            Pem::Certificate => text.contains("-----BEGIN CERTIFICATE-----"),
            // PKCS#8 (`PRIVATE KEY`) or the older `EC`/`RSA PRIVATE KEY`.
            Pem::PrivateKey => text
                .lines()
                .any(|l| l.starts_with("-----BEGIN ") && l.ends_with("PRIVATE KEY-----")),
        }
    }
}

/// One party's TLS files: the CA it trusts, its certificate and its private key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// The fleet CA's certificate: the only issuer accepted from the other side.
    pub root_ca: PathBuf,
    /// This party's certificate.
    pub certificate: PathBuf,
    /// This party's private key (unencrypted PKCS#8).
    pub private_key: PathBuf,
}

impl Identity {
    /// The files of `role` in the keystore `keystore` (the directory make_keystore.sh wrote):
    /// `fleet/ca.cert.pem` and `fleet/<role>/{cert,key}.pem`.
    pub fn in_keystore(keystore: &Path, role: &Role) -> Identity {
        let fleet = keystore.join("fleet");
        let own = fleet.join(role.directory());
        Identity {
            root_ca: fleet.join("ca.cert.pem"),
            certificate: own.join("cert.pem"),
            private_key: own.join("key.pem"),
        }
    }

    /// Reads each file (bounded) and checks it holds what it should, so a missing or wrong
    /// file is an error naming it when the link starts, not a handshake that fails for ever.
    pub fn check(&self) -> Result<(), TlsError> {
        for (path, pem) in [
            (&self.root_ca, Pem::Certificate),
            (&self.certificate, Pem::Certificate),
            (&self.private_key, Pem::PrivateKey),
        ] {
            let text = read_text(path, MAX_PEM_BYTES).map_err(|e| TlsError {
                path: path.clone(),
                reason: e.to_string(),
            })?;
            if !pem.found_in(&text) {
                return Err(TlsError {
                    path: path.clone(),
                    reason: format!("holds no {pem}"),
                });
            }
        }
        Ok(())
    }

    /// The Zenoh configuration entries of these files, for both directions (a router also
    /// connects to other routers): mutual TLS, the other side's name checked against its
    /// certificate on connect, the link closed when a certificate expires.
    pub fn zenoh_entries(&self) -> [(&'static str, String); 8] {
        let path = |p: &Path| serde_json::Value::from(p.to_string_lossy()).to_string();
        [
            (
                "transport/link/tls/root_ca_certificate",
                path(&self.root_ca),
            ),
            (
                "transport/link/tls/listen_certificate",
                path(&self.certificate),
            ),
            (
                "transport/link/tls/listen_private_key",
                path(&self.private_key),
            ),
            (
                "transport/link/tls/connect_certificate",
                path(&self.certificate),
            ),
            (
                "transport/link/tls/connect_private_key",
                path(&self.private_key),
            ),
            ("transport/link/tls/enable_mtls", "true".into()),
            ("transport/link/tls/verify_name_on_connect", "true".into()),
            ("transport/link/tls/close_link_on_expiration", "true".into()),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("metro_ride_tls_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch dir");
        dir
    }

    #[test]
    fn each_role_has_its_place_and_common_name() {
        let car = Car::new("green", "car01").expect("valid");
        let id = Identity::in_keystore(Path::new("/ks"), &Role::Car(car.clone()));
        assert_eq!(id.root_ca, Path::new("/ks/fleet/ca.cert.pem"));
        assert_eq!(
            id.certificate,
            Path::new("/ks/fleet/cars/green/car01/cert.pem")
        );
        assert_eq!(
            id.private_key,
            Path::new("/ks/fleet/cars/green/car01/key.pem")
        );
        assert_eq!(Role::Car(car).common_name(), "metro/green/car01");
        let centre = Identity::in_keystore(Path::new("/ks"), &Role::Centre);
        assert_eq!(centre.certificate, Path::new("/ks/fleet/centre/cert.pem"));
        assert_eq!(Role::Console.common_name(), CONSOLE_COMMON_NAME);
    }

    #[test]
    fn a_missing_or_wrong_file_is_named() {
        let dir = scratch("check");
        let id = Identity {
            root_ca: dir.join("ca.pem"),
            certificate: dir.join("cert.pem"),
            private_key: dir.join("key.pem"),
        };
        let e = id.check().expect_err("nothing there");
        assert_eq!(e.path, id.root_ca, "{e}");
        let cert = "-----BEGIN CERTIFICATE-----\nMIIB\n-----END CERTIFICATE-----\n";
        std::fs::write(&id.root_ca, cert).expect("write");
        std::fs::write(&id.certificate, cert).expect("write");
        std::fs::write(&id.private_key, cert).expect("write");
        let e = id.check().expect_err("a certificate as the key");
        assert_eq!(e.path, id.private_key);
        assert!(e.to_string().ends_with("holds no PEM private key"), "{e}");
        std::fs::write(&id.private_key, "-----BEGIN PRIVATE KEY-----\nMIG\n").expect("write");
        assert_eq!(id.check(), Ok(()));
        std::fs::write(&id.certificate, "not PEM").expect("write");
        assert_eq!(id.check().expect_err("no PEM").path, id.certificate);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_files_enter_both_directions_with_mtls() {
        let id = Identity::in_keystore(Path::new("/ks"), &Role::Centre);
        let mut config = zenoh::Config::default();
        for (key, value) in id.zenoh_entries() {
            config.insert_json5(key, &value).expect(key);
        }
        let get = |key: &str| config.get_json(key).expect(key);
        assert_eq!(get("transport/link/tls/enable_mtls"), "true");
        assert_eq!(get("transport/link/tls/verify_name_on_connect"), "true");
        assert!(get("transport/link/tls/root_ca_certificate").contains("/ks/fleet/ca.cert.pem"));
        assert!(get("transport/link/tls/connect_private_key").contains("/ks/fleet/centre/key.pem"));
        assert!(get("transport/link/tls/listen_certificate").contains("/ks/fleet/centre/cert.pem"));
    }
}
