//! Zenoh client sessions on 127.0.0.1 for the fleet tests and bench: client mode, multicast
//! scouting off, connected to the centre's port; in plain TCP or with a keystore identity's
//! mutual TLS (no access-control rules of the client's own).

use metro_ride::fleet::tls::Identity;
use zenoh::Session;

/// Opens a client session connected to `tcp/127.0.0.1:<port>`.
#[allow(dead_code)]
pub async fn client(port: u16) -> Session {
    open(format!("tcp/127.0.0.1:{port}"), None).await
}

/// Opens a client session connected to `tls/127.0.0.1:<port>` with `identity`'s files.
#[allow(dead_code)]
pub async fn tls_client(port: u16, identity: &Identity) -> Session {
    identity.check().expect("the keystore's files");
    open(format!("tls/127.0.0.1:{port}"), Some(identity)).await
}

async fn open(endpoint: String, identity: Option<&Identity>) -> Session {
    let mut config = zenoh::Config::default();
    let entries = [
        ("mode", "\"client\"".to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
        ("connect/endpoints", format!("[\"{endpoint}\"]")),
    ];
    let tls = identity.map(Identity::zenoh_entries).into_iter().flatten();
    for (key, value) in entries.into_iter().chain(tls) {
        config.insert_json5(key, &value).expect(key);
    }
    zenoh::open(config).await.expect("client session")
}
