//! Bags written by `metro_ride::bag::BagWriter` read back exactly by `metro_ride::bag::read`,
//! describe themselves as rosbag2 does, and stay readable (or fail clearly, never panic) when
//! cut short, killed, or corrupted byte by byte.

#[path = "common/bag_fixture.rs"]
mod bag_fixture;

use std::collections::{BTreeMap, HashSet};
use std::fs;
use std::path::{Path, PathBuf};

use bag_fixture::{samples, samples_in_log_order, topics, Sample, T0};
use metro_ride::bag::metadata::{BagInfo, Durability};
use metro_ride::bag::{
    read_float64_topics, read_messages, BagError, BagReader, BagWriter, RawMessage,
};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro_ride_bag_{name}_{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    dir
}

/// Records the fixture into a fresh bag named `name`; returns its directory and file bytes.
fn fixture_bag(name: &str) -> (PathBuf, Vec<u8>) {
    let dir = scratch(name);
    let bag = bag_fixture::record(&dir, &samples()).expect("record");
    let summary = bag.finish().expect("finish");
    let bytes = fs::read(&summary.mcap_path).expect("read back");
    (dir, bytes)
}

/// What identifies a message: topic, times and payload.
type Key = (String, u64, u64, Vec<u8>);

fn key(m: &RawMessage) -> Key {
    (
        m.topic().to_owned(),
        m.log_time_ns,
        m.publish_time_ns,
        m.data.clone(),
    )
}

fn assert_same_message(got: &RawMessage, want: &Sample) {
    assert_eq!(got.topic(), want.topic);
    assert_eq!(got.schema_name(), want.msg.type_name());
    assert_eq!(
        (got.log_time_ns, got.publish_time_ns),
        (want.log_time_ns, want.publish_time_ns)
    );
    assert_eq!(want.msg.decode_like(&got.data), want.msg, "{}", want.topic);
}

/// Reads every item; `Ok` messages until an optional final error.
fn read_all(reader: BagReader) -> (Vec<RawMessage>, Option<BagError>) {
    let mut messages = Vec::new();
    for item in reader.into_messages() {
        match item {
            Ok(m) => messages.push(m),
            Err(e) => return (messages, Some(e)),
        }
    }
    (messages, None)
}

#[test]
fn every_message_reads_back_exactly_in_log_time_order() {
    let (dir, _) = fixture_bag("exact");
    let want = samples_in_log_order();
    let mcap = BagReader::open(&dir)
        .expect("open")
        .mcap_path()
        .to_path_buf();
    for path in [dir.clone(), mcap] {
        let reader = BagReader::open(&path).expect("open");
        assert!(
            reader.is_indexed(),
            "a finished bag is read through its summary"
        );
        let (got, err) = read_all(reader);
        assert!(err.is_none(), "{err:?}");
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert_same_message(g, w);
        }
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn metadata_yaml_and_the_rosbag2_record_describe_the_bag() {
    let (dir, bytes) = fixture_bag("meta");
    let text = fs::read_to_string(dir.join("metadata.yaml")).expect("metadata.yaml");
    let info = BagInfo::from_metadata_yaml(&text).expect("parses");
    let file = format!("metro_ride_bag_meta_{}_0.mcap", std::process::id());
    let all = samples();
    let last = all.iter().map(|s| s.log_time_ns).max().expect("messages");
    assert_eq!(
        (info.version, info.storage_identifier.as_str()),
        (9, "mcap")
    );
    assert_eq!(info.ros_distro, "jazzy");
    assert_eq!(info.relative_file_paths, vec![file.clone()]);
    assert_eq!(info.message_count, all.len() as u64);
    assert_eq!(info.starting_time.nanoseconds_since_epoch, T0);
    assert_eq!(info.duration.nanoseconds, last - T0);
    assert_eq!(info.files.len(), 1);
    assert_eq!(
        (info.files[0].path.as_str(), info.files[0].message_count),
        (file.as_str(), all.len() as u64)
    );
    let counts: BTreeMap<&str, u64> = info
        .topics_with_message_count
        .iter()
        .map(|t| (t.topic_metadata.name.as_str(), t.message_count))
        .collect();
    for (topic, type_name) in topics() {
        let n = all.iter().filter(|s| s.topic == topic).count() as u64;
        assert_eq!(counts[topic], n, "{topic}");
        let meta = info
            .topics_with_message_count
            .iter()
            .find(|t| t.topic_metadata.name == topic);
        let meta = &meta.expect("listed").topic_metadata;
        assert_eq!(
            (meta.type_name.as_str(), meta.serialization_format.as_str()),
            (type_name, "cdr")
        );
        // rosbag2's `type_description_hash`: the type's RIHS01 hash.
        let hash = metro_ride::msg::lookup(type_name)
            .expect("shipped")
            .type_hash;
        assert!(hash.starts_with("RIHS01_"), "{hash}");
        assert_eq!(meta.type_description_hash, hash, "{topic}");
    }
    let modes = info
        .topics_with_message_count
        .iter()
        .find(|t| t.topic_metadata.name == "/ride/modes");
    let qos = modes.expect("modes").topic_metadata.offered_qos_profiles[0];
    assert_eq!((qos.durability, qos.depth), (Durability::TransientLocal, 1));

    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("present");
    let index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "rosbag2")
        .expect("rosbag2 record");
    let record = mcap::read::metadata(&bytes, index).expect("metadata record");
    let inner: BagInfo =
        serde_yaml_ng::from_str(&record.metadata["serialized_metadata"]).expect("yaml");
    assert_eq!(inner, info);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_mcap_file_is_ros2_profile_with_schemas_from_the_msg_files() {
    let (dir, bytes) = fixture_bag("layout");
    let mut records = mcap::read::LinearReader::new(&bytes).expect("reader");
    match records.next() {
        Some(Ok(mcap::records::Record::Header(h))) => assert_eq!(h.profile, "ros2"),
        other => panic!("first record is not a header: {other:?}"),
    }
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("present");
    let stats = summary.stats.as_ref().expect("Statistics");
    assert_eq!(stats.message_count, samples().len() as u64);
    assert_eq!(summary.schemas.len(), 6, "one schema per type");
    for schema in summary.schemas.values() {
        assert_eq!(schema.encoding, "ros2msg");
        let text = metro_ride::msg::lookup(&schema.name)
            .expect("shipped type")
            .full_definition;
        assert_eq!(schema.data.as_ref(), text.as_bytes(), "{}", schema.name);
    }
    for channel in summary.channels.values() {
        assert_eq!(channel.message_encoding, "cdr");
        let schema = channel.schema.as_ref().expect("a schema");
        let hash = metro_ride::msg::lookup(&schema.name)
            .expect("shipped type")
            .type_hash;
        assert!(hash.starts_with("RIHS01_"), "{hash}");
        assert_eq!(
            channel.metadata["topic_type_hash"], hash,
            "{}",
            channel.topic
        );
        assert!(channel.metadata["offered_qos_profiles"].starts_with("- history: keep_last\n"));
    }
    assert!(summary.chunk_indexes.len() >= 3);
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
    let _ = fs::remove_dir_all(&dir);
}

/// Messages of each chunk of an intact file, with the offset where the chunk record ends.
fn chunks_of(bytes: &[u8]) -> Vec<(u64, Vec<Key>)> {
    let summary = mcap::Summary::read(bytes)
        .expect("summary")
        .expect("present");
    let mut chunks: Vec<_> = summary.chunk_indexes.clone();
    chunks.sort_by_key(|c| c.chunk_start_offset);
    chunks
        .iter()
        .map(|c| {
            let keys = summary
                .stream_chunk(bytes, c)
                .expect("chunk")
                .map(|m| {
                    let m = m.expect("message");
                    (
                        m.channel.topic.clone(),
                        m.log_time,
                        m.publish_time,
                        m.data.to_vec(),
                    )
                })
                .collect();
            (c.chunk_start_offset + c.chunk_length, keys)
        })
        .collect()
}

/// The messages a reader must deliver from the first `cut` bytes: those of the chunks that
/// end before the cut, stable-sorted by log time.
fn expected_after_cut(chunks: &[(u64, Vec<Key>)], cut: usize) -> Vec<Key> {
    let mut keys: Vec<Key> = chunks
        .iter()
        .filter(|(end, _)| *end <= cut as u64)
        .flat_map(|(_, k)| k.clone())
        .collect();
    keys.sort_by_key(|k| k.1);
    keys
}

#[test]
fn a_linear_scan_reads_what_the_summary_path_reads() {
    let (dir, bytes) = fixture_bag("linear");
    let summary = mcap::read::footer(&bytes).expect("footer").summary_start as usize;
    let (indexed, _) = read_all(BagReader::from_bytes("intact", bytes.clone()).expect("open"));
    let reader = BagReader::from_bytes("no summary", bytes[..summary].to_vec()).expect("open");
    assert!(!reader.is_indexed());
    let (scanned, err) = read_all(reader);
    assert_eq!(
        scanned.iter().map(key).collect::<Vec<_>>(),
        indexed.iter().map(key).collect::<Vec<_>>()
    );
    let Some(BagError::Damaged { damage, .. }) = err else {
        panic!("a file without footer must report damage, got {err:?}");
    };
    assert!(damage.reason.contains("not finished"), "{damage}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_cut_at_any_length_keeps_the_complete_chunks_and_never_panics() {
    let (dir, bytes) = fixture_bag("cut");
    let chunks = chunks_of(&bytes);
    for cut in 0..=bytes.len() {
        let opened = BagReader::from_bytes("cut", bytes[..cut].to_vec());
        if cut < mcap::MAGIC.len() {
            assert!(matches!(opened, Err(BagError::NotMcap { .. })), "cut {cut}");
            continue;
        }
        let (got, err) = read_all(opened.expect("an MCAP prefix opens"));
        let want = expected_after_cut(&chunks, cut);
        assert_eq!(
            got.iter().map(key).collect::<Vec<_>>(),
            want,
            "cut at {cut}"
        );
        match (cut == bytes.len(), err) {
            (true, None) => {}
            (false, Some(BagError::Damaged { damage, .. })) => assert!(!damage.reason.is_empty()),
            (whole, err) => panic!("cut at {cut} (whole file: {whole}): unexpected end {err:?}"),
        }
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn flipped_bytes_are_detected_and_never_deliver_wrong_messages() {
    let (dir, bytes) = fixture_bag("flip");
    let originals: HashSet<Key> = chunks_of(&bytes).into_iter().flat_map(|(_, k)| k).collect();
    let mut undetected = Vec::new();
    for at in 0..bytes.len() {
        for pattern in [0xffu8, 0x01] {
            let mut damaged = bytes.clone();
            damaged[at] ^= pattern;
            let Ok(reader) = BagReader::from_bytes("flipped", damaged) else {
                assert!(
                    at < 8,
                    "only a broken start magic fails to open (byte {at})"
                );
                continue;
            };
            let (got, err) = read_all(reader);
            assert!(
                got.iter().all(|m| originals.contains(&key(m))),
                "byte {at}: altered message delivered"
            );
            if err.is_none() {
                undetected.push(at);
            }
        }
    }
    assert!(
        undetected.is_empty(),
        "flips not reported as damage at bytes {undetected:?}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn overwritten_runs_of_bytes_never_panic() {
    let (dir, bytes) = fixture_bag("smash");
    let mut state = 0x4d52_3733_u64;
    for _ in 0..2000 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let at = (state >> 33) as usize % bytes.len();
        let len = 1 + (state >> 20) as usize % 64;
        let fill = (state >> 12) as u8;
        let mut damaged = bytes.clone();
        let end = (at + len).min(damaged.len());
        damaged[at..end].fill(fill);
        if let Ok(reader) = BagReader::from_bytes("smashed", damaged) {
            let _ = read_all(reader);
        }
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_killed_recording_keeps_what_was_flushed() {
    let dir = scratch("killed");
    let all = samples();
    let (flushed_part, lost_part) = all.split_at(2 * bag_fixture::FLUSH_EVERY);
    let mut bag = BagWriter::create(&dir).expect("create");
    for s in flushed_part {
        bag_fixture::write_one(&mut bag, s).expect("write");
    }
    bag.flush().expect("flush");
    for s in &lost_part[..10] {
        bag_fixture::write_one(&mut bag, s).expect("write");
    }
    assert_eq!(bag.flushed_messages(), flushed_part.len() as u64);
    // kill -9: no destructor runs, the open chunk in memory is lost.
    std::mem::forget(bag);

    let mut want = flushed_part.to_vec();
    want.sort_by_key(|s| s.log_time_ns);
    let (got, err) = read_all(BagReader::open(&dir).expect("open"));
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_same_message(g, w);
    }
    let Some(BagError::Damaged { damage, .. }) = err else {
        panic!("expected damage, got {err:?}");
    };
    assert!(damage.reason.contains("not finished"), "{damage}");
    let info =
        BagInfo::from_metadata_yaml(&fs::read_to_string(dir.join("metadata.yaml")).expect("yaml"))
            .expect("metadata.yaml of a killed bag still parses");
    assert_eq!(info.message_count, flushed_part.len() as u64);

    let fixed = scratch("recovered");
    let recovery = metro_ride::bag::recover(&dir, &fixed).expect("recover");
    assert_eq!(recovery.messages, want.len() as u64);
    assert!(recovery.damage.is_some());
    let reader = BagReader::open(&fixed).expect("open the recovered bag");
    assert!(reader.is_indexed(), "the recovered bag is finished");
    // The copy keeps each channel's type hash.
    for channel in reader.channels() {
        let hash = metro_ride::msg::lookup(&channel.schema_name)
            .expect("shipped type")
            .type_hash;
        assert_eq!(
            channel.metadata.get("topic_type_hash").map(String::as_str),
            Some(hash),
            "{}",
            channel.topic
        );
    }
    let (again, err) = read_all(reader);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(
        again.iter().map(key).collect::<Vec<_>>(),
        got.iter().map(key).collect::<Vec<_>>()
    );
    let _ = fs::remove_dir_all(&dir);
    let _ = fs::remove_dir_all(&fixed);
}

#[test]
fn unwritable_paths_are_clear_errors() {
    let file = scratch("a_file");
    fs::write(&file, b"not a directory").expect("file");
    let err = BagWriter::create(file.join("bag"))
        .err()
        .expect("cannot create under a file");
    let text = err.to_string();
    assert!(matches!(err, BagError::Io { .. }), "{err:?}");
    assert!(
        text.contains(&file.display().to_string()) && text.contains("ot a directory"),
        "{text}"
    );
    let err = BagWriter::create(&file)
        .err()
        .expect("a file is not a bag directory");
    assert!(matches!(err, BagError::NotADirectory { .. }), "{err:?}");
    let err = BagWriter::create("/proc/metro_ride_bag")
        .err()
        .expect("no bags in /proc");
    assert!(err.to_string().contains("/proc/metro_ride_bag"), "{err}");
    let _ = fs::remove_file(&file);
}

#[test]
fn float64_inputs_are_read_in_log_time_order_and_other_topics_summarised() {
    let (dir, _) = fixture_bag("inputs");
    let log = read_float64_topics(&dir, &["/train/speed", "/train/load"]).expect("inputs");
    assert!(log.damage.is_none());
    let want: Vec<(usize, u64, f64)> = samples_in_log_order()
        .iter()
        .filter_map(|s| {
            let index = ["/train/speed", "/train/load"]
                .iter()
                .position(|t| *t == s.topic)?;
            match s.msg {
                bag_fixture::Msg::Float64(v) => Some((index, s.log_time_ns, v.data)),
                _ => None,
            }
        })
        .collect();
    let got: Vec<(usize, u64, f64)> = log
        .samples
        .iter()
        .map(|s| (s.topic_index, s.log_time_ns, s.value))
        .collect();
    assert_eq!(got, want);
    assert_eq!((log.count(0), log.count(1)), (20, 2));
    assert_eq!(
        log.skipped.values().sum::<u64>(),
        samples().len() as u64 - 22
    );
    let line = log.skipped_summary().expect("other topics");
    assert!(
        line.starts_with("skipped 65 messages on 5 other topics: /clock (20), "),
        "{line}"
    );

    let err = read_float64_topics(&dir, &["/ride/comfort"]).expect_err("not Float64");
    let text = err.to_string();
    assert!(
        text.contains("/ride/comfort") && text.contains("ride_msgs/msg/RideComfort"),
        "{text}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_damaged_input_bag_still_gives_the_inputs_before_the_damage() {
    let (dir, bytes) = fixture_bag("damaged_inputs");
    let chunks = chunks_of(&bytes);
    let cut = chunks[2].0 as usize + 3;
    let mcap_path: PathBuf = fs::read_dir(&dir)
        .expect("dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .expect("mcap file");
    fs::write(&mcap_path, &bytes[..cut]).expect("truncate");
    let log = read_float64_topics(&dir, &["/train/speed"]).expect("still readable");
    let want = expected_after_cut(&chunks, cut)
        .iter()
        .filter(|k| k.0 == "/train/speed")
        .count();
    assert_eq!(log.samples.len(), want);
    assert!(want > 0);
    let warning = log.damage_warning().expect("damage reported");
    assert!(
        warning.contains(&format!("using the {want} input messages")),
        "{warning}"
    );
    let _ = fs::remove_dir_all(&dir);
}

fn data_bag(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn bags_from_an_independent_writer_are_read() {
    let topics = ["/train/speed", "/train/load"];
    let line = read_float64_topics(data_bag("line_segment"), &topics).expect("line_segment");
    assert!(line.damage.is_none() && line.skipped.is_empty());
    assert!(
        line.count(0) >= 1000 && line.count(1) >= 100,
        "{} {}",
        line.count(0),
        line.count(1)
    );
    assert!(line
        .samples
        .windows(2)
        .all(|w| w[0].log_time_ns <= w[1].log_time_ns));
    let top = line
        .samples
        .iter()
        .filter(|s| s.topic_index == 0)
        .map(|s| s.value)
        .fold(0.0, f64::max);
    assert!((top - 75.0 / 3.6).abs() < 0.5, "top speed {top}");

    let stop = read_float64_topics(data_bag("station_stop"), &topics).expect("station_stop");
    let loads: Vec<f64> = stop
        .samples
        .iter()
        .filter(|s| s.topic_index == 1)
        .map(|s| s.value)
        .collect();
    assert!(loads.contains(&0.4) && loads.contains(&0.8) && loads.contains(&1.0));

    let bad = read_float64_topics(data_bag("bad_inputs"), &topics).expect("bad_inputs");
    let speeds: Vec<f64> = bad
        .samples
        .iter()
        .filter(|s| s.topic_index == 0)
        .map(|s| s.value)
        .collect();
    assert!(
        speeds.iter().any(|v| v.is_nan()),
        "NaN passes through unchanged"
    );
    assert!(speeds.iter().any(|v| *v < 0.0) && speeds.contains(&1e6));
    let loads: Vec<f64> = bad
        .samples
        .iter()
        .filter(|s| s.topic_index == 1)
        .map(|s| s.value)
        .collect();
    assert!(loads.contains(&7.0) && loads.contains(&-1.0));
    assert!(read_messages(data_bag("bad_inputs")).all(|m| m.is_ok()));
}
