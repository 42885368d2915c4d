"""An rclpy peer for the tests: one rclpy context (one Fast DDS participant, rmw_fastrtps_cpp)
on its own DDS domain, one node, and an executor spinning in a thread.

    with RclpyPeer(domain_id=201) as peer:
        comfort = peer.subscribe("/ride/comfort", RideComfort)
        speed = peer.publisher("/train/speed", Float64)
        ...
        got = comfort.wait_for(lambda msgs: len(msgs) >= 3, timeout=10)
        answer = peer.call(client, request, timeout=5)

Every subscription and publisher it makes records the incompatible-QoS events rcl reports for
it (``Inbox.incompatible``, ``peer.incompatible``): an endpoint of the node whose QoS cannot
match what a ROS 2 node asks for shows up there. Call :func:`ros2_env.activate` first (the
tests do), and create it only inside the lo-only network namespace (checked here).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any

import netns
import rclpy
from rclpy.context import Context
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy._rclpy_pybind11 import InvalidHandle
from rclpy.executors import ExternalShutdownException, ShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)


def qos(reliable: bool = True, transient_local: bool = False, depth: int = 10) -> QoSProfile:
    """A keep-last QoS profile."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if transient_local
                    else DurabilityPolicy.VOLATILE))


class WaitTimeout(AssertionError):
    """The awaited condition did not hold in time; ``samples`` holds what did arrive."""

    def __init__(self, msg: str, samples: list):
        super().__init__(msg)
        self.samples = samples


class Inbox:
    """What one subscription received (with the receive time), in order, thread-safe."""

    def __init__(self, topic: str):
        self.topic = topic
        self._cond = threading.Condition()
        self._items: list[tuple[float, Any]] = []
        self.incompatible: list[Any] = []

    def _on_message(self, msg: Any) -> None:
        with self._cond:
            self._items.append((time.time(), msg))
            self._cond.notify_all()

    def _on_incompatible(self, event: Any) -> None:
        with self._cond:
            self.incompatible.append(event)
            self._cond.notify_all()

    def messages(self) -> list:
        with self._cond:
            return [m for _, m in self._items]

    def timed(self) -> list[tuple[float, Any]]:
        """(receive time, message) pairs."""
        with self._cond:
            return list(self._items)

    def wait_for(self, predicate: Callable[[list], bool] = bool, timeout: float = 20.0) -> list:
        """Wait until ``predicate(messages so far)`` holds; return the messages."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                msgs = [m for _, m in self._items]
                if predicate(msgs):
                    return msgs
                left = deadline - time.monotonic()
                if left <= 0:
                    raise WaitTimeout(f"{self.topic}: condition not met within {timeout} s "
                                      f"({len(msgs)} messages received)", msgs)
                self._cond.wait(min(left, 0.2))


class RclpyPeer:
    """An rclpy context, node and spinning executor on ``domain_id`` (see the module doc)."""

    def __init__(self, domain_id: int, node_name: str = "rclpy_probe"):
        self.domain_id = domain_id
        self.node_name = node_name
        self.context = Context()
        self.node: Node | None = None
        self.executor: SingleThreadedExecutor | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.incompatible: dict[str, list] = {}

    def __enter__(self) -> "RclpyPeer":
        netns.require_private_netns("an rclpy participant")
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.node = rclpy.create_node(self.node_name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, name="rclpy-spin", daemon=True)
        self._thread.start()
        return self

    def _spin(self) -> None:
        while not self._stop.is_set() and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.1)
            except (ExternalShutdownException, ShutdownException):
                return
            except InvalidHandle:
                continue  # an entity destroyed while the wait set held it: wait again

    def __exit__(self, *exc) -> None:
        # Stop spinning first: nothing is destroyed while the executor waits on it.
        self._stop.set()
        self._thread.join(timeout=5)
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    # --- endpoints ------------------------------------------------------------------------

    def subscribe(self, topic: str, msg_type: Any, profile: QoSProfile | None = None,
                  node: Node | None = None) -> Inbox:
        inbox = Inbox(topic)
        (node or self.node).create_subscription(
            msg_type, topic, inbox._on_message, profile or qos(),
            event_callbacks=SubscriptionEventCallbacks(incompatible_qos=inbox._on_incompatible))
        return inbox

    def publisher(self, topic: str, msg_type: Any, profile: QoSProfile | None = None):
        events = self.incompatible.setdefault(topic, [])
        return self.node.create_publisher(
            msg_type, topic, profile or qos(),
            event_callbacks=PublisherEventCallbacks(incompatible_qos=events.append))

    # --- services -------------------------------------------------------------------------

    def call(self, client: Any, request: Any, timeout: float) -> Any:
        """Call a service through ``client`` (of a node this executor spins); the response, or
        a TimeoutError after ``timeout`` s."""
        future = client.call_async(request)
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            client.remove_pending_request(future)
            raise TimeoutError(f"{client.srv_name}: no response within {timeout} s")
        return future.result()

    def service(self, srv_type: Any, name: str, timeout: float = 20.0) -> Any:
        """A client on this peer's node for ``name``, once the service is available."""
        client = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=timeout):
            raise WaitTimeout(f"service {name} not available within {timeout} s", [])
        return client

    def first_call(self, node_name: str, srv_type: Any, service: str, request: Any,
                   timeout: float) -> float:
        """Seconds from a fresh node's fresh client finding ``service`` available
        (wait_for_service) to the response of its first call; ``math.inf`` after ``timeout``.

        The node has an executor of its own, spun here and destroyed with it in this thread:
        destroying a node while the shared executor waits on it in another thread breaks that
        executor (rclpy raises InvalidHandle there)."""
        node = rclpy.create_node(node_name, context=self.context)
        executor = SingleThreadedExecutor(context=self.context)
        try:
            executor.add_node(node)
            client = node.create_client(srv_type, service)
            if not client.wait_for_service(timeout_sec=10.0):
                raise WaitTimeout(f"{node_name}: {service} not available within 10 s", [])
            t0 = time.monotonic()
            future = client.call_async(request)
            executor.spin_until_future_complete(future, timeout_sec=timeout)
            return time.monotonic() - t0 if future.done() else math.inf
        finally:
            executor.shutdown(timeout_sec=1.0)
            node.destroy_node()

    # --- graph ----------------------------------------------------------------------------

    def wait_graph(self, predicate: Callable[[], Any], timeout: float, what: str) -> Any:
        """Poll ``predicate()`` (a graph query) until it returns a true value; return it."""
        deadline = time.monotonic() + timeout
        while True:
            value = predicate()
            if value:
                return value
            if time.monotonic() > deadline:
                raise WaitTimeout(f"{what}: not seen in the ROS graph within {timeout} s", [])
            time.sleep(0.1)
