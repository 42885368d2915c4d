//! Zenoh's errors as an operator reads them.
//!
//! Zenoh's `ZError` prints `<message> at <source file>:<line>.` for itself and each cause, the
//! file being the path of the crate's source on the build machine. That path says nothing to
//! whoever runs the centre or the node; [`reason`] keeps the messages and the causes, and drops
//! the locations.

use std::fmt::Display;

/// `error`'s text without Zenoh's ` at <path>.rs:<line>.` source locations.
pub fn reason(error: &impl Display) -> String {
    without_locations(&error.to_string())
}

fn without_locations(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(" at ") {
        let (before, after) = rest.split_at(at);
        out.push_str(before);
        match location_len(&after[" at ".len()..]) {
            Some(len) => rest = &after[" at ".len() + len..],
            None => {
                out.push_str(" at ");
                rest = &after[" at ".len()..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// The length of a leading `<path>.rs:<line>` (and the `.` after it), if `text` starts with one.
fn location_len(text: &str) -> Option<usize> {
    let path_end = text.find(".rs:")?;
    let path = &text[..path_end];
    if path.is_empty() || path.contains(char::is_whitespace) {
        return None;
    }
    let line_start = path_end + ".rs:".len();
    let digits = text[line_start..]
        .bytes()
        .take_while(u8::is_ascii_digit)
        .count();
    if digits == 0 {
        return None;
    }
    let end = line_start + digits;
    Some(if text[end..].starts_with('.') {
        end + 1
    } else {
        end
    })
}

#[cfg(test)]
mod tests {
    use super::without_locations;

    #[test]
    fn drops_every_source_location_and_keeps_the_causes() {
        let zenoh = "Can not create a new TCP listener bound to tcp/127.0.0.1:7447: Address in use (os error 98) at /root/.cargo/registry/src/index-abc/zenoh-link-tcp-1.10.2/src/unicast.rs:371. - Caused by bind failed at io/zenoh-transport/src/manager.rs:42.";
        assert_eq!(
            without_locations(zenoh),
            "Can not create a new TCP listener bound to tcp/127.0.0.1:7447: Address in use (os error 98) - Caused by bind failed"
        );
    }

    #[test]
    fn leaves_an_at_that_is_no_location() {
        for text in [
            "listener at tcp/127.0.0.1:7447 refused",
            "stopped at line.rs: unknown",
            "no session at all",
        ] {
            assert_eq!(without_locations(text), text);
        }
    }
}
