//! `metro_ride replay` of several bags (a fleet's cars) in parallel: every output bag holds the
//! same messages as the bag's own single replay, the total counts every bag's inputs, `--check`
//! runs per bag, and a failing bag fails the run without hiding the others.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use metro_ride::bag::read_messages;

const INPUT_BAGS: [&str; 3] = ["station_stop", "line_segment", "bad_inputs"];

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro_ride_many_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn replay(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .arg("replay")
        .args(args)
        .output()
        .expect("run metro_ride replay")
}

/// (topic, log time, bytes) of every message.
fn dump(bag: &Path) -> Vec<(String, u64, Vec<u8>)> {
    read_messages(bag)
        .map(|m| {
            let m = m.expect("message");
            (m.topic().to_string(), m.log_time_ns, m.data)
        })
        .collect()
}

/// The input count of a "replayed N input messages" line.
fn inputs_replayed(stdout: &str) -> Vec<usize> {
    stdout
        .lines()
        .filter_map(|l| l.strip_prefix("replayed "))
        .filter_map(|l| l.split(' ').next()?.parse().ok())
        .collect()
}

#[test]
fn many_bags_replay_as_each_alone() {
    let inputs: Vec<PathBuf> = INPUT_BAGS.iter().map(|b| data(b)).collect();
    let many = tmp("out");
    let mut args: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    args.extend([Path::new("--out"), many.as_path()]);
    let o = replay(&args);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut total = 0;
    for (name, input) in INPUT_BAGS.iter().zip(&inputs) {
        let alone = tmp(&format!("alone_{name}"));
        let a = replay(&[input.as_path(), Path::new("--out"), alone.as_path()]);
        assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
        let n = inputs_replayed(&String::from_utf8_lossy(&a.stdout));
        assert_eq!(n.len(), 1);
        total += n[0];
        // Same machine, same kernels: the parallel replay must not change a single byte.
        assert_eq!(dump(&many.join(name)), dump(&alone), "{name}");
        let _ = std::fs::remove_dir_all(alone);
    }
    let per_bag_and_total = inputs_replayed(&stdout);
    assert_eq!(per_bag_and_total.len(), INPUT_BAGS.len() + 1, "{stdout}");
    assert_eq!(
        per_bag_and_total.last(),
        Some(&INPUT_BAGS.len()),
        "{stdout}"
    );
    let total_line = stdout.lines().last().expect("a total line");
    assert!(
        total_line.contains(&format!("({total} input messages)"))
            && total_line.contains("messages/s in total"),
        "{total_line}"
    );
    let _ = std::fs::remove_dir_all(many);
}

#[test]
fn check_runs_per_bag_and_one_failure_fails_the_run() {
    let expected: Vec<PathBuf> = ["station_stop_expected", "line_segment_expected"]
        .iter()
        .map(|b| data(b))
        .collect();
    let mut args: Vec<&Path> = expected.iter().map(PathBuf::as_path).collect();
    args.push(Path::new("--check"));
    let o = replay(&args);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(stdout.matches("check passed").count(), 2, "{stdout}");

    // An inputs-only bag has nothing to check: that bag fails (exit 2, as alone), the other is
    // still checked.
    let mixed = [
        expected[0].as_path(),
        data("line_segment").as_path(),
        Path::new("--check"),
    ]
    .map(Path::to_path_buf);
    let o = replay(&mixed.iter().map(PathBuf::as_path).collect::<Vec<_>>());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{stdout}");
    assert_eq!(stdout.matches("check passed").count(), 1, "{stdout}");
    assert!(stdout.contains("holds no /ride/comfort"), "{stdout}");
}

#[test]
fn two_bags_with_one_name_are_refused() {
    let out = tmp("dup");
    let a = data("station_stop");
    let o = replay(&[a.as_path(), a.as_path(), Path::new("--out"), out.as_path()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("--out: two bags would both be written to"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written");
}
