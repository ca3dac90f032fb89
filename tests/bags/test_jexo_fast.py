"""The Jexo replay's fast reader (MCAP + CDR fields) gives the rosbags path's inputs and
series on every shipped Jexo bag, the series of the numpy geometry the cell used before, and
rejects a malformed message with an InputError naming it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from pcrc_nodes.bags.io.rawmcap import read_mcap
from pcrc_nodes.bags.jexo import JEXO_SCENARIOS, read_inputs, replay_series, run_inputs
from pcrc_nodes.core.jexo.controller import Guide
from pcrc_nodes.core.jexo.guidance import ClosedPath, guidance_force
from pcrc_nodes.core.jexo.params import JexoParams
from pcrc_nodes.errors import InputError

BAGS = Path(__file__).resolve().parents[2] / "bags"
STORE = get_typestore(Stores.ROS2_JAZZY)
INPUT_TOPICS = (
    "/jexo/grip/sum",
    "/jexo/grip/frame",
    "/jexo/grip/reaction",
    "/jexo/pcrc/arbiter/authority",
    "/jexo/jexo/laser/pose",
    "/jexo/handlebar/wrench",
)


def _same_events(a: list[Any], b: list[Any]) -> None:
    assert len(a) == len(b)
    for (sa, ca, va), (sb, cb, vb) in zip(a, b, strict=True):
        assert (sa, ca) == (sb, cb)
        if isinstance(va, np.ndarray):
            assert va.dtype == vb.dtype and np.array_equal(va, vb)
        else:
            assert va == vb and type(va) is type(vb)


@pytest.mark.parametrize("key", sorted(JEXO_SCENARIOS))
def test_fast_reader_gives_the_rosbags_inputs_and_series(key: str) -> None:
    """Same events in the same order, the same counted inputs, and the same series, exactly,
    both ways."""
    fast = read_inputs(BAGS / key)
    full = read_inputs(BAGS / key, decoder="full")
    _same_events(fast.events, full.events)
    assert fast.counts.accepted == full.counts.accepted
    assert fast.rejected == full.rejected == {}  # the live cell's own messages: none rejected
    assert run_inputs(fast.events) == run_inputs(full.events)


def _numpy_distances(self: Guide, point: np.ndarray) -> list[float]:
    return [float(np.linalg.norm(guidance_force(point, p, self.params)[1])) for p in self.paths]


def _numpy_many(self: ClosedPath, xs: np.ndarray, ys: np.ndarray) -> list[float]:
    path, params = np.array(self.corners), JexoParams()
    return [
        float(np.linalg.norm(guidance_force(np.array([x, y]), path, params)[1]))
        for x, y in zip(xs.tolist(), ys.tolist(), strict=True)
    ]


def _numpy_command(self: Guide, point: np.ndarray, standoff: float, active: bool) -> Any:
    if not active:
        self._active = False
        return None
    if not self._active and self.relock:
        self.path = self.nearest(point)
    self._active = True
    return guidance_force(point, self.paths[self.path], self.params, standoff)[0]


@pytest.mark.parametrize("key", sorted(JEXO_SCENARIOS))
def test_series_equal_the_numpy_geometry_series(key: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """The replay with the cell's former numpy path geometry (guidance_force per path and
    sample) gives the very same series: the plain-float geometry changed no value."""
    fast = replay_series(BAGS / key)
    monkeypatch.setattr(Guide, "distances", _numpy_distances)
    monkeypatch.setattr(ClosedPath, "distances", _numpy_many)
    monkeypatch.setattr(Guide, "command", _numpy_command)
    assert replay_series(BAGS / key, decoder="full") == fast


def _small_bag(
    tmp_path: Path, change: dict[tuple[str, int], bytes] | None = None, storage: str = "mcap"
) -> Path:
    """jexo_mixed's inputs up to its 400th F_H sample (4 s) rewritten as a new bag, message
    ``i`` of a topic replaced by ``change[(topic, i)]``."""
    src = sorted((BAGS / "jexo_mixed").glob("*.mcap"))
    raw = read_mcap(src, lambda t: t in INPUT_TOPICS)
    t_end = int(raw.topics["/jexo/handlebar/wrench"].log_times[399])
    path = tmp_path / "bag"
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=8, storage_plugin=plugin) as w:
        for topic in INPUT_TOPICS:
            rt = raw.topics[topic]
            conn = w.add_connection(topic, rt.msgtype, typestore=STORE)
            for i, (t, s, e) in enumerate(zip(rt.log_times, rt.starts, rt.ends, strict=True)):
                if t <= t_end:
                    w.write(conn, int(t), (change or {}).get((topic, i), raw.data[s:e]))
    return path


def _message(topic: str, i: int = 0) -> tuple[Any, bytes]:
    raw = read_mcap(sorted((BAGS / "jexo_mixed").glob("*.mcap")), lambda t: t == topic)
    rt = raw.topics[topic]
    data = raw.data[rt.starts[i] : rt.ends[i]]
    return STORE.deserialize_cdr(data, rt.msgtype), data


def _cdr(msg: Any, topic: str) -> bytes:
    types = {
        "/jexo/grip/frame": "sensor_msgs/msg/Image",
        "/jexo/grip/sum": "sensor_msgs/msg/JointState",
    }
    msgtype = types.get(topic, "diagnostic_msgs/msg/DiagnosticArray")
    return bytes(STORE.serialize_cdr(msg, msgtype))


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_rewritten_bag_replays_the_same_both_ways(tmp_path: Path, storage: str) -> None:
    """A bag written by rosbags (not the recorder) reads the same both ways; a sqlite3 one,
    which the fast reader leaves to rosbags, too."""
    from pcrc_nodes.bags.jexo_fast import fast_inputs

    bag = _small_bag(tmp_path, storage=storage)
    assert (fast_inputs(bag) is None) == (storage == "sqlite3")
    fast = read_inputs(bag)
    assert sum(c == 5 for _, c, _ in fast.events) == 400
    _same_events(fast.events, read_inputs(bag, decoder="full").events)


def _bad() -> dict[str, tuple[tuple[str, int], bytes]]:
    """Malformed messages, by what must be named: truncated CDR, a grip/sum's names and
    positions of different lengths (the figures' F_G: no node input)."""
    _, pose = _message("/jexo/jexo/laser/pose", 5)
    gsum, _ = _message("/jexo/grip/sum", 6)
    gsum.position = gsum.position[:-1]
    return {
        "truncated": (("/jexo/jexo/laser/pose", 5), pose[:40]),
        "names but": (("/jexo/grip/sum", 6), _cdr(gsum, "/jexo/grip/sum")),
    }


def test_messages_the_node_rejects_are_counted_not_raised(tmp_path: Path) -> None:
    """A status-less decision and a 10 x 15 frame (valid CDR the live node rejects) are left
    out and counted by the node's reasons, the same both ways."""
    arb, _ = _message("/jexo/pcrc/arbiter/authority", 2)
    arb.status = []
    frame, _ = _message("/jexo/grip/frame", 4)
    frame.width = 15
    change = {
        ("/jexo/pcrc/arbiter/authority", 2): _cdr(arb, ""),
        ("/jexo/grip/frame", 4): _cdr(frame, "/jexo/grip/frame"),
    }
    bag = _small_bag(tmp_path, change)
    fast, full = read_inputs(bag), read_inputs(bag, decoder="full")
    want = {"confidence.not_authority": 1, "grip_frame.bad_shape": 1}
    assert fast.rejected == full.rejected == want
    _same_events(fast.events, full.events)
    clean = read_inputs(_small_bag(tmp_path / "clean"))
    assert len(clean.events) - len(fast.events) == 2


@pytest.mark.parametrize("what", ["truncated", "names but"])
def test_a_malformed_message_is_an_input_error_naming_it(tmp_path: Path, what: str) -> None:
    """InputError with the bag, the topic, the message's index and the reason; through
    `pcrc report` one line on stderr and exit code 2, no traceback."""

    (topic, i), data = _bad()[what]
    bag = _small_bag(tmp_path, {(topic, i): data})
    with pytest.raises(InputError, match=f"{bag}: {topic}: message {i}: .*{what}"):
        replay_series(bag)


def test_pcrc_report_names_a_malformed_message_without_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`pcrc report` on a bag with a truncated message: one error line, exit code 2."""
    from pcrc_nodes.cli.main import main

    (topic, i), data = _bad()["truncated"]
    bag = _small_bag(tmp_path, {(topic, i): data})
    with pytest.raises(SystemExit) as exc:
        main(["report", str(bag), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert f"pcrc: error: {bag}: {topic}: message {i}: truncated" in err
    assert "Traceback" not in err
