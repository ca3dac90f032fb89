"""Reading bags: the fast decoder (own MCAP reader, CDR fields straight from the bytes, held
samples only) gives exactly what the full one (rosbags builds every message, every sample
extracted) gives, on every shipped bag; malformed messages are counted with their reason."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from pcrc_nodes.bags.live import SCENARIO_CELLS
from pcrc_nodes.bags.reader import BagContents, read_bag
from pcrc_nodes.bags.replay import replay, replay_signals
from pcrc_nodes.bags.scenarios import BAGS, case_for
from pcrc_nodes.cli.main import main
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES
from pcrc_nodes.core.stream.replay import Columns
from pcrc_nodes.launch.cell import ROOT

SHIPPED = [k for k in SCENARIO_CELLS if (BAGS / f"{k}.expect.yaml").exists()]


def _same_samples(a: BagContents, b: BagContents) -> None:
    assert (a.namespace, a.duration_ns, a.message_count) == (
        b.namespace,
        b.duration_ns,
        b.message_count,
    )
    assert (a.rejected, a.invalid) == (b.rejected, b.invalid)
    assert set(a.driver) == set(b.driver)  # streams are independent: their order is free
    for stream, samples in a.driver.items():
        other = b.driver[stream]
        assert len(samples) == len(other), stream
        assert [t for t, _ in samples] == [t for t, _ in other], stream
        if not samples:
            continue
        names = samples[0][1].keys()
        assert all(f.keys() == names for _, f in other), stream
        for k in names:
            if stream == "pcrc/signals":  # a dict of signals per message
                assert [f[k] for _, f in samples] == [f[k] for _, f in other], (stream, k)
                continue
            va = samples.values[k] if isinstance(samples, Columns) else [f[k] for _, f in samples]
            vb = np.array([f[k] for _, f in other])
            assert np.array_equal(np.asarray(va), vb), (stream, k)


@pytest.mark.parametrize("key", SHIPPED)
def test_fast_path_equals_full_path_on_every_shipped_bag(key: str) -> None:
    """Same driver samples (stamps and values, bit for bit), counts and rejections; the same
    signal rows on every tick and the same decisions, bit for bit."""
    fast = read_bag(BAGS / key, outputs=False)
    full = read_bag(BAGS / key, outputs=False, decoder="full")
    assert any(isinstance(s, Columns) for s in fast.driver.values()) or key.startswith("maze")
    _same_samples(fast, full)
    case = case_for(key)
    assert replay_signals(fast, case) == replay_signals(full, case, held_only=False)
    new = replay(fast, case)
    old = replay(full, case, held_only=False)
    assert [(r.t, r.state, r.phi) for r in new] == [(r.t, r.state, r.phi) for r in old]


def test_recorded_outputs_are_the_same_messages() -> None:
    """With outputs, both decoders give the recorded decisions (the control values)."""
    fast = read_bag(BAGS / "anbot_exp1")
    full = read_bag(BAGS / "anbot_exp1", decoder="full")
    assert fast.outputs.keys() == full.outputs.keys()

    def omega(b: BagContents) -> list[Any]:
        return [(m.header.stamp.sec, list(m.position)) for m in b.outputs["pcrc/control_value"]]

    assert omega(fast) == omega(full) and len(omega(fast)) > 100


STORE = get_typestore(Stores.ROS2_JAZZY)


def _header(stamp_ns: int, frame: str) -> Any:
    T = STORE.types
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    return T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](sec, nsec), frame)


def _joint_state(stamp_ns: int, names: list[str] | None = None) -> bytes:
    """A JointState serialised by rosbags (no trailing bytes; rclpy's may have some)."""
    n = list(names if names is not None else JOINT_NAMES)
    pos = np.array([0.1 * i + stamp_ns * 1e-9 for i in range(len(n))])
    m = STORE.types["sensor_msgs/msg/JointState"](
        _header(stamp_ns, "base_link"), n, pos, np.zeros(0), np.zeros(0)
    )
    return bytes(STORE.serialize_cdr(m, "sensor_msgs/msg/JointState"))


def _pose(stamp_ns: int) -> bytes:
    T = STORE.types
    pose = T["geometry_msgs/msg/Pose"](
        T["geometry_msgs/msg/Point"](stamp_ns * 1e-9, 0.5, 0.25),
        T["geometry_msgs/msg/Quaternion"](0.0, 0.0, 0.0, 1.0),
    )
    m = T["geometry_msgs/msg/PoseStamped"](_header(stamp_ns, "wall"), pose)
    return bytes(STORE.serialize_cdr(m, "geometry_msgs/msg/PoseStamped"))


def _write(path: Path, rows: list[tuple[str, str, int, bytes]], storage: str = "mcap") -> Path:
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=8, storage_plugin=plugin) as w:
        conns: dict[str, Any] = {}
        for topic, msgtype, t, raw in rows:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=STORE)
            w.write(conns[topic], t, raw)
    return path


def _rows() -> list[tuple[str, str, int, bytes]]:
    out = []
    for k in range(30):
        t = 1_000_000_000 + k * 10_000_000
        out.append(("/cell/joint_states", "sensor_msgs/msg/JointState", t, _joint_state(t)))
        out.append(("/cell/nozzle/pose", "geometry_msgs/msg/PoseStamped", t, _pose(t)))
    t = 2_000_000_000  # this joint state goes back in time: rejected as the live node does
    out.append(("/cell/joint_states", "sensor_msgs/msg/JointState", t, _joint_state(10**9)))
    return out


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_small_bags_read_the_same_both_ways(tmp_path: Path, storage: str) -> None:
    """A bag written here (MCAP: the fast decoder; sqlite3: rosbags underneath) reads as the
    full decoder reads it, the backward stamp counted."""
    bag = _write(tmp_path / "bag", _rows(), storage)
    fast, full = read_bag(bag), read_bag(bag, decoder="full")
    _same_samples(fast, full)
    assert fast.rejected == {"joint_states": 1} and fast.namespace == "/cell"
    assert len(fast.driver["joint_states"]) == 30 and len(fast.driver["nozzle/pose"]) == 30
    assert isinstance(fast.driver["joint_states"], Columns) == (storage == "mcap")
    if storage == "mcap":  # one .mcap file opened alone reads the same
        _same_samples(read_bag(next(bag.glob("*.mcap"))), full)


def test_trailing_bytes_are_accepted_as_the_live_nodes_accept_them(tmp_path: Path) -> None:
    """rclpy's serialiser may leave bytes after the content and rclpy reads such messages, so
    the live nodes use them; the fast decoder does too (rosbags, stricter, counts them)."""
    rows = [(topic, msgtype, t, raw + b"\x00" * 8) for topic, msgtype, t, raw in _rows()[:-1]]
    bag = _write(tmp_path / "bag", rows)
    fast = read_bag(bag)
    assert fast.invalid == {} and len(fast.driver["joint_states"]) == 30
    assert read_bag(bag, decoder="full").invalid == {
        "joint_states: undecodable": 30,
        "nozzle/pose: undecodable": 30,
    }


def test_malformed_messages_are_counted_with_their_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Truncated and garbage joint states, and one lacking a joint, are left out and counted
    by reason (and `pcrc evaluate` reports them); the valid ones read as if the bad ones were
    not there; no traceback."""
    good = [_joint_state(1_000_000_000 + k * 10_000_000) for k in range(20)]
    bad = [
        good[3][: len(good[3]) // 2],  # truncated
        b"\x00\x01\x00\x00" + bytes(range(200, 240)),  # garbage after a valid header
        b"\x42\x42\x00\x00" + good[3][4:],  # not CDR
        _joint_state(1_500_000_000, ["shoulder_pan_joint"]),  # 5 joints missing
    ]
    rows = []
    for k, raw in enumerate(good):
        rows.append(("/cell/joint_states", "sensor_msgs/msg/JointState", 10**9 + k * 10**7, raw))
        if k % 5 == 4:
            t = 10**9 + k * 10**7 + 1
            rows.append(("/cell/joint_states", "sensor_msgs/msg/JointState", t, bad[k // 5]))
    _write(tmp_path / "bag", rows)
    fast = read_bag(tmp_path / "bag")
    assert fast.invalid == {
        "joint_states: truncated": 2,
        "joint_states: bad_encapsulation": 1,
        "joint_states: missing_field": 1,
    }
    assert fast.message_count == 24 and len(fast.driver["joint_states"]) == 20
    with pytest.raises(SystemExit):  # the bag has joint states only: no tick for C1
        main(
            [
                "evaluate",
                str(ROOT / "config" / "anbot_grit_blasting.yaml"),
                str(tmp_path / "bag"),
                "-o",
                str(tmp_path / "out.csv"),
            ]
        )
    err = capsys.readouterr().err
    assert "2 malformed message(s) dropped (joint_states: truncated)" in err
    assert "Traceback" not in err
    full = read_bag(tmp_path / "bag", decoder="full")  # rosbags' view of the same bytes
    assert sum(full.invalid.values()) == 4 and len(full.driver["joint_states"]) == 20
    for (sa, fa), (sb, fb) in zip(
        fast.driver["joint_states"], full.driver["joint_states"], strict=True
    ):
        assert sa == sb and np.array_equal(fa["position"], fb["position"])


def test_a_damaged_mcap_file_is_an_input_error_or_still_read(tmp_path: Path) -> None:
    """Cut short or with bytes flipped anywhere, a bag either reads (what is left, malformed
    messages counted) or raises InputError naming it; never another exception."""
    from pcrc_nodes.errors import InputError

    src = _write(tmp_path / "bag", _rows())
    mcap = next(src.glob("*.mcap"))
    blob = mcap.read_bytes()
    rng = np.random.default_rng(7)
    damaged = [blob[:n] for n in rng.integers(0, len(blob), 12)]
    for _ in range(24):
        b = bytearray(blob)
        for i in rng.integers(0, len(b), 3):
            b[i] ^= 0xFF
        damaged.append(bytes(b))
    outcomes = []
    for data in damaged:
        mcap.write_bytes(data)
        try:
            outcomes.append(type(read_bag(src)).__name__)
        except InputError as e:
            assert str(src) in str(e)
            outcomes.append("InputError")
    assert set(outcomes) <= {"BagContents", "InputError"} and "InputError" in outcomes
