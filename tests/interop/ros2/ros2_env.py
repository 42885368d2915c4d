"""The ROS 2 environment of tests/interop/test_rclpy.py: rclpy from .venv (PyPI wheels) and the
interface package ride_msgs that tests/interop/ros2/install.sh builds from msg/ with colcon.

:func:`activate` does in this process what ``source target/ros2_ws/install/setup.bash`` does for
a shell, before rclpy is imported:

* ``RMW_IMPLEMENTATION=rmw_fastrtps_cpp`` (the one RMW the wheels bring), ``AMENT_PREFIX_PATH``
  (the install prefix of ride_msgs, then .venv, where the wheels' packages are), ``PYTHONPATH``
  and ``sys.path`` (the generated Python package);
* ``LD_LIBRARY_PATH`` gets the install's ``lib/``: rcl and the type support dispatch look
  libraries up there at run time (``rcpputils::find_library_path`` reads the variable when it is
  called), but the dynamic loader reads it only at process start, so the ride_msgs libraries
  are also loaded here, once, with ``RTLD_GLOBAL``: the generated Python extension modules then
  find their ``DT_NEEDED`` libraries already loaded, by soname. The wheels' own libraries need
  nothing: their bootstrap (``ros_wheels_bootstrapper.pth`` in .venv) re-executes every Python
  of .venv once at start with ``LD_LIBRARY_PATH`` set to them.

It starts no DDS participant (that happens in the tests, inside the lo-only namespace).
``python tests/interop/ros2/ros2_env.py --check`` (run by install.sh) activates, imports every
generated ride_msgs type, loads its type support and prints the type hashes.
"""

from __future__ import annotations

import ctypes
import importlib.util
import json
import os
import sys
from functools import cache
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[3]
PACKAGE = "ride_msgs"
RMW = "rmw_fastrtps_cpp"
INSTALL_HINT = "tests/interop/ros2/install.sh installs it (.ci/run runs it)"


class Ros2Missing(RuntimeError):
    """The wheels or the ride_msgs build are not there; the message says what and how to get it."""


def target_dir() -> Path:
    """$CARGO_TARGET_DIR (relative to the repo when relative), else target/."""
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO_ROOT / "target"))
    return target if target.is_absolute() else REPO_ROOT / target


def install_prefix() -> Path:
    """ride_msgs's install prefix in the colcon workspace install.sh builds."""
    return target_dir() / "ros2_ws" / "install" / PACKAGE


def _site_packages(prefix: Path) -> Path:
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    return prefix / "lib" / version / "site-packages"


def _prepend(var: str, entry: str) -> None:
    parts = [p for p in os.environ.get(var, "").split(os.pathsep) if p and p != entry]
    os.environ[var] = os.pathsep.join([entry, *parts])


def _preload(lib_dir: Path) -> None:
    """Load every library of ``lib_dir`` with RTLD_GLOBAL, in whatever order their dependencies
    on each other allow (passes until none is left or a pass loads nothing)."""
    pending = sorted(lib_dir.glob("lib*.so"))
    while pending:
        failed: list[tuple[Path, OSError]] = []
        for lib in pending:
            try:
                ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            except OSError as e:
                failed.append((lib, e))
        if len(failed) == len(pending):
            raise Ros2Missing(f"cannot load the ride_msgs libraries of {lib_dir}: "
                              + "; ".join(str(e) for _, e in failed))
        pending = [lib for lib, _ in failed]


_active = False


def activate() -> None:
    """Set this process up for rclpy and ride_msgs (idempotent); raise :class:`Ros2Missing`
    naming what is missing."""
    global _active
    if _active:
        return
    if importlib.util.find_spec("rclpy") is None:
        raise Ros2Missing(f"rclpy is not installed in {sys.prefix}: {INSTALL_HINT}")
    if not os.environ.get("_ROS_WHEELS_BOOTSTRAP_COMPLETE"):
        raise Ros2Missing(f"{sys.executable} did not run the ROS wheels' bootstrap "
                          "(ros_wheels_bootstrapper.pth; started with -S or -I?)")
    prefix = install_prefix()
    marker = prefix / "share" / PACKAGE / "msg" / "RideComfort.json"
    if not marker.is_file():
        raise Ros2Missing(f"ride_msgs is not built ({marker} is missing): {INSTALL_HINT}")
    os.environ["RMW_IMPLEMENTATION"] = RMW
    os.environ["AMENT_PREFIX_PATH"] = os.pathsep.join([str(prefix), sys.prefix])
    _prepend("LD_LIBRARY_PATH", str(prefix / "lib"))
    site = str(_site_packages(prefix))
    _prepend("PYTHONPATH", site)
    if site not in sys.path:
        sys.path.insert(0, site)
    _preload(prefix / "lib")
    _active = True


@cache
def type_description_file(type_name: str) -> dict:
    """The type description rosidl generated for ``type_name`` ("pkg/msg/Name" or
    "pkg/srv/Name"): share/<pkg>/<kind>/<Name>.json under the ament prefixes, with
    ``type_description_msg`` (the TypeDescription) and ``type_hashes``."""
    from ament_index_python.packages import get_package_share_directory

    pkg, kind, name = type_name.split("/")
    path = Path(get_package_share_directory(pkg)) / kind / f"{name}.json"
    return json.loads(path.read_text())


def type_hash_string(type_name: str) -> str:
    """The RIHS01 hash rosidl computed for ``type_name`` (its own entry of ``type_hashes``)."""
    for entry in type_description_file(type_name)["type_hashes"]:
        if entry["type_name"] == type_name:
            return entry["hash_string"]
    raise KeyError(f"{type_name} has no hash of its own in its description file")


def message_type(type_name: str):
    """The generated Python class of "pkg/msg/Name"."""
    pkg, kind, name = type_name.split("/")
    module = importlib.import_module(f"{pkg}.{kind}")
    return getattr(module, name)


def _check() -> int:
    activate()
    from rclpy.type_support import check_for_type_support

    names = sorted(p.stem for p in (install_prefix() / "share" / PACKAGE / "msg").glob("*.msg"))
    for name in names:
        type_name = f"{PACKAGE}/msg/{name}"
        cls = message_type(type_name)
        check_for_type_support(cls)  # loads the C type support through the preloaded libraries
        cls()
        print(f"{type_name}: {type_hash_string(type_name)}")
    print(f"ros2_env: rclpy and {len(names)} ride_msgs types usable from {sys.executable} "
          f"(AMENT_PREFIX_PATH={os.environ['AMENT_PREFIX_PATH']})")
    return 0


if __name__ == "__main__":
    if sys.argv[1:] != ["--check"]:
        sys.exit(f"usage: {sys.argv[0]} --check")
    try:
        sys.exit(_check())
    except Ros2Missing as e:
        sys.exit(f"ros2_env: {e}")
