"""A small Cyclone DDS (Python) peer library for metro_ride's interop tests.

Talks ROS 2 on the wire: DDS topic ``rt/<ros topic>``, DDS type ``pkg::msg::dds_::T_`` (the
classes of :mod:`ros_types`, built from msg/*.msg), XCDR1 data representation, QoS set
explicitly on every endpoint. Every participant must live in the test's lo-only network
namespace with the loopback discovery config (see netns.py / netns.sh); :class:`Peer` refuses
to start otherwise.

    with Peer(domain_id) as p:
        w = p.writer("/ride/comfort", "RideComfort")            # reliable, volatile, keep-last 10
        r = p.reader("/train/speed", ros_types.Float64, qos=best_effort())
        wait_matched(w, timeout=10)
        w.write(ros_types.RideComfort(speed=12.0))
        samples = wait_for(r, lambda s: len(s) >= 3, timeout=5)

Everything blocks for a bounded time only: every wait takes a timeout and raises
:class:`WaitTimeout` (with what it collected) when it runs out.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from typing import Any

import netns
import ros_types
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.internal import InvalidSample
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

__all__ = [
    "Peer",
    "WaitTimeout",
    "best_effort",
    "dds_topic",
    "publish",
    "reliable_volatile",
    "take_all",
    "transient_local",
    "wait_for",
    "wait_matched",
]


# --- QoS ------------------------------------------------------------------------------------

def _qos(reliable: bool, transient_local: bool, depth: int) -> Qos:
    policies = [
        Policy.Reliability.Reliable(duration(milliseconds=100))
        if reliable
        else Policy.Reliability.BestEffort,
        Policy.Durability.TransientLocal if transient_local else Policy.Durability.Volatile,
        Policy.History.KeepLast(depth),
        # XCDR1, as ROS 2 rmw implementations, RustDDS and Fast DDS 2.x write it.
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    if transient_local:
        # Cyclone keeps a transient-local writer's history for late joiners per the
        # DurabilityService history, which defaults to keep-last 1; rmw_cyclonedds sets it to
        # the History depth, and so do we.
        policies.append(Policy.DurabilityService(
            cleanup_delay=0, history=Policy.History.KeepLast(depth),
            max_samples=-1, max_instances=-1, max_samples_per_instance=-1))
    return Qos(*policies)


def reliable_volatile(depth: int = 10) -> Qos:
    """ROS 2's default profile (``ros2 topic pub``, rclcpp): reliable, volatile, keep last 10."""
    return _qos(True, False, depth)


def transient_local(depth: int = 10) -> Qos:
    """Reliable, transient-local, keep last ``depth`` (latched topics, e.g. /ride/modes): a
    transient-local reader also gets the writer's last samples when it joins late."""
    return _qos(True, True, depth)


def best_effort(depth: int = 5) -> Qos:
    """Best-effort, volatile (``sensor_data``, where ``ros2 topic echo`` starts)."""
    return _qos(False, False, depth)


def dds_topic(name: str) -> str:
    """ROS topic ``/a/b`` -> DDS topic ``rt/a/b``; a name already starting ``rt/`` is kept."""
    if name.startswith("rt/"):
        return name
    if not name.startswith("/"):
        raise ValueError(f"give an absolute ROS topic (/a/b) or a DDS topic (rt/a/b): {name!r}")
    return "rt" + name


# --- participant ----------------------------------------------------------------------------

class Peer:
    """A Cyclone DDS participant (context manager) with helpers to create endpoints.

    ``domain``: DDS domain id; default ``$ROS_DOMAIN_ID`` or 0 (Cyclone does not read
    ROS_DOMAIN_ID itself). Topic and type arguments: ROS (``/ride/comfort``) or DDS
    (``rt/ride/comfort``) topic names; a :mod:`ros_types` class or a type name
    (``RideComfort``, ``ride_msgs/msg/RideComfort``).
    """

    def __init__(self, domain: int | None = None):
        if domain is None:
            domain = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
        self.domain = domain
        self.participant: DomainParticipant | None = None
        self._topics: dict[str, Topic] = {}
        self._endpoints: list[Any] = []

    def __enter__(self) -> "Peer":
        netns.require_private_netns("a Cyclone DDS participant")
        self.participant = DomainParticipant(self.domain)
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _dp(self) -> DomainParticipant:
        if self.participant is None:
            raise RuntimeError("use Peer as a context manager (with Peer(...) as p:)")
        return self.participant

    def topic(self, name: str, msg_type: type | str) -> Topic:
        """The (cached) topic ``name`` of ``msg_type``."""
        cls = ros_types.get(msg_type) if isinstance(msg_type, str) else msg_type
        dds_name = dds_topic(name)
        t = self._topics.get(dds_name)
        if t is None:
            t = Topic(self._dp(), dds_name, cls)
            self._topics[dds_name] = t
        elif t.data_type is not cls:
            raise ValueError(f"topic {dds_name} already created with {t.data_type.__name__}")
        return t

    def writer(self, topic: str, msg_type: type | str, qos: Qos | None = None) -> DataWriter:
        """A DataWriter (default QoS: :func:`reliable_volatile`)."""
        w = DataWriter(self._dp(), self.topic(topic, msg_type), qos=qos or reliable_volatile())
        self._endpoints.append(w)
        return w

    def reader(self, topic: str, msg_type: type | str, qos: Qos | None = None) -> DataReader:
        """A DataReader (default QoS: :func:`reliable_volatile`)."""
        r = DataReader(self._dp(), self.topic(topic, msg_type), qos=qos or reliable_volatile())
        self._endpoints.append(r)
        return r

    def close(self) -> None:
        """Delete endpoints, topics and the participant (idempotent)."""
        for e in reversed(self._endpoints):
            e.__del__()
        for t in self._topics.values():
            t.__del__()
        if self.participant is not None:
            self.participant.__del__()
        self._endpoints.clear()
        self._topics.clear()
        self.participant = None


# --- waiting --------------------------------------------------------------------------------

class WaitTimeout(AssertionError):
    """A bounded wait ran out. ``samples``: what was collected until then."""

    def __init__(self, msg: str, samples: list | None = None):
        super().__init__(msg)
        self.samples = samples if samples is not None else []


def take_all(reader: DataReader, max_samples: int = 1000) -> list:
    """Take every valid sample available now (non-blocking). Each sample carries the DDS
    ``sample_info`` attribute (source_timestamp, publication_handle, ...)."""
    out = []
    while True:
        batch = reader.take(N=100)
        out.extend(s for s in batch if not isinstance(s, InvalidSample))
        if len(batch) < 100 or len(out) >= max_samples:
            return out


def wait_for(
    reader: DataReader,
    predicate: Callable[[list], bool] = lambda samples: len(samples) > 0,
    timeout: float = 10.0,
    poll: float = 0.02,
    max_samples: int = 100_000,
) -> list:
    """Take samples from ``reader`` until ``predicate(all samples taken so far)`` is true;
    return them. Raises :class:`WaitTimeout` after ``timeout`` seconds (or once
    ``max_samples`` were taken without the predicate holding)."""
    samples: list = []
    deadline = time.monotonic() + timeout
    while True:
        samples.extend(take_all(reader))
        if predicate(samples):
            return samples
        if len(samples) >= max_samples:
            raise WaitTimeout(f"{len(samples)} samples taken, predicate still false", samples)
        if time.monotonic() >= deadline:
            raise WaitTimeout(
                f"predicate still false after {timeout} s ({len(samples)} samples taken)", samples
            )
        time.sleep(poll)


def feed_until(
    reader: DataReader,
    predicate: Callable[[list], bool],
    *feeds: tuple[DataWriter, Any],
    timeout: float = 20.0,
    rate_hz: float = 20.0,
) -> list:
    """Write every ``(writer, msg)`` of ``feeds`` once per period at ``rate_hz``, as a live
    telemetry stream does, until ``predicate`` holds for the samples taken from ``reader``;
    return those samples. Raises :class:`WaitTimeout`.

    A finite burst written once ``wait_matched`` saw the writer match is not enough: discovery
    is not symmetric, and the remote reader may match this writer later (up to a builtin
    heartbeat period), dropping what a volatile writer sent in between."""
    samples: list = []
    period = 1.0 / rate_hz
    deadline = time.monotonic() + timeout
    next_t = time.monotonic()
    while True:
        for writer, msg in feeds:
            writer.write(msg)
        samples.extend(take_all(reader))
        if predicate(samples):
            return samples
        if time.monotonic() >= deadline:
            raise WaitTimeout(
                f"predicate still false after {timeout} s of feeding ({len(samples)} samples taken)",
                samples,
            )
        next_t += period
        time.sleep(max(0.0, next_t - time.monotonic()))


def wait_matched(entity: DataReader | DataWriter, count: int = 1, timeout: float = 10.0,
                 ever: bool = False) -> int:
    """Wait until a writer has ``count`` matched readers (or a reader ``count`` matched
    writers); return the count. With ``ever``, count the matches made so far
    (total_count), including peers that have already left again. Raises
    :class:`WaitTimeout`."""
    if isinstance(entity, DataWriter):
        status = entity.get_publication_matched_status
    else:
        status = entity.get_subscription_matched_status
    deadline = time.monotonic() + timeout
    while True:
        st = status()
        n = st.total_count if ever else st.current_count
        if n >= count:
            return n
        if time.monotonic() >= deadline:
            raise WaitTimeout(f"{n} matched after {timeout} s, wanted {count}")
        time.sleep(0.02)


def publish(writer: DataWriter, msgs: Iterable[Any], rate_hz: float = 10.0) -> int:
    """Write ``msgs`` (a finite iterable) at ``rate_hz``; return how many were written."""
    period = 1.0 / rate_hz
    n = 0
    next_t = time.monotonic()
    for m in msgs:
        writer.write(m)
        n += 1
        next_t += period
        time.sleep(max(0.0, next_t - time.monotonic()))
    return n
