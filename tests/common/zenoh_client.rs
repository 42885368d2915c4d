//! A Zenoh client session on 127.0.0.1 for the fleet test and bench: client mode, multicast
//! scouting off, connected to the centre's port.

use zenoh::Session;

/// Opens a client session connected to `tcp/127.0.0.1:<port>`.
pub async fn client(port: u16) -> Session {
    let mut config = zenoh::Config::default();
    for (key, value) in [
        ("mode", "\"client\"".to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
        ("connect/endpoints", format!("[\"tcp/127.0.0.1:{port}\"]")),
    ] {
        config.insert_json5(key, &value).expect("valid setting");
    }
    zenoh::open(config).await.expect("client session")
}
