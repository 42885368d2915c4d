"""Independent readers on the bags `metro_ride::bag::BagWriter` writes.

The Rust example `examples/write_test_bag.rs` records every message type the node records
(Float64, RideComfort, RideRms, RideModes, DiagnosticArray, Clock) and writes a JSON sidecar of
what it recorded. This test reads the bag with:

* the Python `mcap` library + `mcap-ros2-support`: every message decodes from the schema embedded
  in the file and its fields equal the sidecar; the schema text is the `.msg` files of `msg/`;
  the summary has Statistics, zstd chunk indexes and the `rosbag2` metadata record; each
  channel's `topic_type_hash` (and `metadata.yaml`'s `type_description_hash`) is the RIHS01 hash
  rosbags computes from the channel's schema;
* `rosbags` (`AnyReader` and the rosbag2 `Reader` on the directory, i.e. through
  `metadata.yaml`): every message deserialises and equals the sidecar;
* crash safety with the example's `--live` mode: after `kill -9` the flushed chunks are read by
  the Python stream reader and, once `metro_ride bag recover` has made a finished copy, by
  rosbags and the `mcap` library; after SIGTERM the bag is finished and complete.

Run: `.venv/bin/python -m pytest tests/interop/test_bag_readers.py` (set CARGO_TARGET_DIR to reuse a
build; the example is built with `cargo build --release --example write_test_bag`; the recovery
uses `metro_ride` from the `bin_dir` fixture, i.e. `cargo build --release` first).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
from ruamel.yaml import YAML

ROOT = Path(__file__).resolve().parents[2]
SEPARATOR = "=" * 80


def build_example(name: str) -> Path:
    """Builds an example and returns its executable (from cargo's JSON messages)."""
    cmd = ["cargo", "build", "--release", "--example", name,
           "--message-format=json-render-diagnostics"]
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == name:
            if msg.get("executable"):
                return Path(msg["executable"])
    raise RuntimeError(f"cargo did not report the {name} executable")


@pytest.fixture(scope="session")
def example() -> Path:
    return build_example("write_test_bag")


@pytest.fixture(scope="session")
def bag(example: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict]]:
    out = tmp_path_factory.mktemp("bags") / "fixture"
    sidecar = out.with_suffix(".json")
    subprocess.run([str(example), str(out), "--json", str(sidecar)], check=True)
    return out, json.loads(sidecar.read_text())["messages"]


def mcap_file(bag_dir: Path) -> Path:
    (only,) = bag_dir.glob("*.mcap")
    return only


def plain(value):
    """A decoded message (mcap_ros2 or rosbags object) as plain dicts, lists and numbers."""
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if hasattr(value, "tolist"):  # numpy arrays from rosbags
        return plain(value.tolist())
    if dataclasses.is_dataclass(value):
        return {f.name: plain(getattr(value, f.name))
                for f in dataclasses.fields(value)
                if f.name != "__msgtype__" and not f.name.isupper()}  # constants
    slots = getattr(type(value), "__slots__", None)
    if slots:
        return {name: plain(getattr(value, name)) for name in slots}
    return value


def same(a, b) -> bool:
    """Exact equality, with NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, (float, int)):
        return a == b or (math.isnan(a) and math.isnan(float(b)))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def msg_file(type_name: str) -> Path:
    package, _, name = type_name.split("/")
    own = ROOT / "msg" / "msg" / f"{name}.msg"
    if package == "ride_msgs":
        return own
    return ROOT / "msg" / "deps" / package / "msg" / f"{name}.msg"


# ------------------------------------------------------------------------------------------
# mcap + mcap-ros2-support


def test_mcap_decodes_every_message_from_the_embedded_schema(bag):
    bag_dir, expected = bag
    with mcap_file(bag_dir).open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        got = list(reader.iter_decoded_messages(log_time_order=False))
    assert len(got) == len(expected)
    for (schema, channel, message, decoded), want in zip(got, expected):
        assert channel.topic == want["topic"]
        assert schema.name == want["type"] and schema.encoding == "ros2msg"
        assert channel.message_encoding == "cdr"
        assert message.log_time == want["log_time_ns"]
        assert message.publish_time == want["publish_time_ns"]
        assert same(plain(decoded), want["message"]), (want["topic"], plain(decoded))


def test_schemas_are_the_msg_files_with_their_dependencies(bag):
    bag_dir, expected = bag
    with mcap_file(bag_dir).open("rb") as f:
        schemas = make_reader(f).get_summary().schemas.values()
    assert {s.name for s in schemas} == {m["type"] for m in expected}
    for schema in schemas:
        parts = schema.data.decode().split(SEPARATOR + "\n")
        assert parts[0] == msg_file(schema.name).read_text()
        for part in parts[1:]:
            head, _, body = part.partition("\n")
            assert head.startswith("MSG: ")
            assert body == msg_file(head[len("MSG: "):]).read_text(), head


def test_summary_statistics_chunks_and_rosbag2_metadata(bag):
    bag_dir, expected = bag
    with mcap_file(bag_dir).open("rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
        metadata = list(reader.iter_metadata())
    assert header.profile == "ros2"
    stats = summary.statistics
    assert stats.message_count == len(expected)
    assert stats.message_start_time == min(m["log_time_ns"] for m in expected)
    assert stats.message_end_time == max(m["log_time_ns"] for m in expected)
    per_topic = {}
    for m in expected:
        per_topic[m["topic"]] = per_topic.get(m["topic"], 0) + 1
    counts = {summary.channels[cid].topic: n for cid, n in stats.channel_message_counts.items()}
    assert counts == per_topic
    assert len(summary.chunk_indexes) >= 3
    assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
    assert all(c.message_index_offsets for c in summary.chunk_indexes if c.message_end_time)
    (record,) = [m for m in metadata if m.name == "rosbag2"]
    info = YAML(typ="safe").load(record.metadata["serialized_metadata"])
    assert info["version"] == 9 and info["ros_distro"] == "jazzy"
    assert info["message_count"] == len(expected)


def rihs01_of_schema(name: str, text: str) -> str:
    """The RIHS01 hash rosbags computes from a `ros2msg` schema (the type and its dependencies)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(text, name))
    return store.hash_rihs01(name)


def test_channels_carry_rosbag2_qos_metadata_and_the_type_hash(bag):
    bag_dir, expected = bag
    durability = {m["topic"]: m["qos_durability"] for m in expected}
    with mcap_file(bag_dir).open("rb") as f:
        summary = make_reader(f).get_summary()
    topics = YAML(typ="safe").load((bag_dir / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"]["topics_with_message_count"]
    yaml_hash = {t["topic_metadata"]["name"]: t["topic_metadata"]["type_description_hash"]
                 for t in topics}
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        # rosbag2's topic_type_hash: the RIHS01 hash, as rosbags computes it from the schema.
        want = rihs01_of_schema(schema.name, schema.data.decode())
        assert channel.metadata["topic_type_hash"] == want
        assert yaml_hash[channel.topic] == want
        (qos,) = YAML(typ="safe").load(channel.metadata["offered_qos_profiles"])
        assert set(qos) == {
            "history", "depth", "reliability", "durability", "deadline", "lifespan",
            "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions"}
        assert qos["durability"] == durability[channel.topic]
        assert qos["deadline"] == {"sec": 9223372036, "nsec": 854775807}


def test_records_and_crcs_pass_a_doctor_like_check(bag):
    """What `mcap doctor` checks, done with the Python library (the CLI is usually absent):
    CRCs of every chunk and of the data section, chunk time bounds, and indexes that point at
    the chunks and messages they describe."""
    from mcap.records import Chunk, ChunkIndex, DataEnd, Footer, Header, MessageIndex

    bag_dir, expected = bag
    path = mcap_file(bag_dir)
    with path.open("rb") as f:
        records = list(StreamReader(f, emit_chunks=True, validate_crcs=True).records)
    assert isinstance(records[0], Header) and isinstance(records[-1], Footer)
    chunks = [r for r in records if isinstance(r, Chunk)]
    assert chunks and all(c.uncompressed_crc != 0 for c in chunks)
    (data_end,) = [r for r in records if isinstance(r, DataEnd)]
    assert data_end.data_section_crc != 0
    assert sum(len(r.records) for r in records if isinstance(r, MessageIndex)) == len(expected)
    with path.open("rb") as f:
        messages = [m for _, _, m in make_reader(f, validate_crcs=True).iter_messages()]
    assert len(messages) == len(expected)
    data = path.read_bytes()
    indexes = [r for r in records if isinstance(r, ChunkIndex)]
    assert len(indexes) == len(chunks)
    for index, chunk in zip(sorted(indexes, key=lambda i: i.chunk_start_offset), chunks):
        assert data[index.chunk_start_offset] == 0x06  # a chunk record starts there
        assert (index.message_start_time, index.message_end_time) == (
            chunk.message_start_time, chunk.message_end_time)
        assert index.compressed_size == len(chunk.data)


# ------------------------------------------------------------------------------------------
# rosbags


def sort_key(m):
    return (m["log_time_ns"], m["topic"], json.dumps(m["message"], sort_keys=True))


def test_rosbags_anyreader_reads_the_directory(bag):
    from rosbags.highlevel import AnyReader

    bag_dir, expected = bag
    got = []
    with AnyReader([bag_dir]) as reader:
        assert reader.message_count == len(expected)
        for connection, timestamp, raw in reader.messages():
            decoded = reader.deserialize(raw, connection.msgtype)
            got.append({"topic": connection.topic, "log_time_ns": timestamp,
                        "type": connection.msgtype, "message": plain(decoded)})
    want = [{k: m[k] for k in ("topic", "log_time_ns", "type", "message")} for m in expected]
    got.sort(key=sort_key)
    want.sort(key=sort_key)
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert same(g, w), (g["topic"], g["log_time_ns"])


def test_rosbags_reader_takes_metadata_yaml(bag):
    from rosbags.rosbag2 import Reader

    bag_dir, expected = bag
    with Reader(bag_dir) as reader:
        assert reader.message_count == len(expected)
        assert reader.ros_distro == "jazzy"
        assert reader.start_time == min(m["log_time_ns"] for m in expected)
        topics = reader.topics
        assert {t: info.msgtype for t, info in topics.items()} == {
            m["topic"]: m["type"] for m in expected}
        modes = [c for c in reader.connections if c.topic == "/ride/modes"][0]
        (qos,) = modes.ext.offered_qos_profiles
        assert qos.durability.name == "TRANSIENT_LOCAL" and qos.depth == 1
        assert sum(1 for _ in reader.messages()) == len(expected)


# ------------------------------------------------------------------------------------------
# crash safety


def start_live(example: Path, out: Path) -> subprocess.Popen:
    proc = subprocess.Popen([str(example), "--live", str(out)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def wait_for_flushes(proc: subprocess.Popen, flushes: int) -> int:
    flushed = 0
    for _ in range(flushes):
        word, count = proc.stdout.readline().split()
        assert word == "flushed"
        flushed = int(count)
    return flushed


def stream_messages(path: Path) -> tuple[int, Exception | None]:
    """Messages the Python stream reader gets before the file ends or breaks."""
    count = 0
    try:
        with path.open("rb") as f:
            for record in StreamReader(f).records:
                count += isinstance(record, Message)
    except Exception as err:  # the stream reader's own end-of-data errors
        return count, err
    return count, None


def test_kill_9_leaves_every_flushed_chunk_readable(example, bin_dir, tmp_path):
    out = tmp_path / "killed"
    proc = start_live(example, out)
    flushed = wait_for_flushes(proc, 2)
    time.sleep(0.4)  # mid-way to the next flush: these messages are only in memory
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    count, err = stream_messages(mcap_file(out))
    assert err is not None, "a killed recording has no footer"
    assert count >= flushed > 0
    meta = YAML(typ="safe").load((out / "metadata.yaml").read_text())
    listed = meta["rosbag2_bagfile_information"]["message_count"]
    assert flushed <= listed <= count

    # Recovered into a finished bag by `metro_ride bag recover`, standard readers take it whole.
    fixed = tmp_path / "recovered"
    subprocess.run([str(bin_dir / "metro_ride"), "bag", "recover", str(out), str(fixed)],
                   check=True)
    from rosbags.highlevel import AnyReader

    with AnyReader([fixed]) as reader:
        values = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert values == [float(i) for i in range(count)]
    with mcap_file(fixed).open("rb") as f:
        assert make_reader(f).get_summary().statistics.message_count == count


def test_sigterm_finishes_the_bag(example, tmp_path):
    out = tmp_path / "terminated"
    proc = start_live(example, out)
    wait_for_flushes(proc, 1)
    proc.send_signal(signal.SIGTERM)
    rest = proc.stdout.read().split()
    assert proc.wait(timeout=10) == 0
    total = int(rest[rest.index("finished") + 1])
    with mcap_file(out).open("rb") as f:
        assert make_reader(f).get_summary().statistics.message_count == total
    from rosbags.highlevel import AnyReader

    with AnyReader([out]) as reader:
        values = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert values == [float(i) for i in range(total)]


def test_sigint_finishes_the_bag_too(example, tmp_path):
    out = tmp_path / "interrupted"
    proc = start_live(example, out)
    wait_for_flushes(proc, 1)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=10) == 0
    with mcap_file(out).open("rb") as f:
        assert make_reader(f).get_summary().statistics.message_count > 0


def test_a_full_disk_stops_the_recording_with_a_clear_error(example, tmp_path):
    """Records into a 24 kB tmpfs (in a private mount namespace) until it is full."""
    mnt, copy = tmp_path / "small", tmp_path / "copy"
    mnt.mkdir()
    script = (f"mount -t tmpfs -o size=24k tmpfs {mnt} || exit 99; "
              f"{example} --live {mnt}/bag; status=$?; cp -r {mnt}/bag {copy}; exit $status")
    proc = subprocess.run(["unshare", "-m", "sh", "-c", script], capture_output=True,
                          text=True, timeout=120)
    if proc.returncode == 99:
        pytest.skip(f"cannot mount a private tmpfs here: {proc.stderr.strip()}")
    # A crash before recording (no "ready") is a failure, not a reason to skip.
    assert "ready" in proc.stdout, proc.stdout + proc.stderr
    assert proc.returncode == 1
    assert "disk full" in proc.stderr and str(mnt) in proc.stderr, proc.stderr
    flushed = [int(line.split()[1]) for line in proc.stdout.splitlines()
               if line.startswith("flushed ")]
    count, err = stream_messages(mcap_file(copy))
    assert err is not None and count >= flushed[-1] > 0
    left = list(copy.glob("*.tmp")) + list(copy.glob(".*.tmp-*"))
    assert not left, f"no temporary file left behind: {left}"


if __name__ == "__main__":
    raise SystemExit(pytest.main([__file__, "-v"]))
