"""Shipped Jexo bags (the exoskeleton cell, an extension): record a seeded scenario through the
live cell ``jexo_assist`` (all its nodes), and replay the assist node's recorded inputs through
the same :class:`~pcrc_nodes.core.jexo.assist.AssistPipeline` the assist node runs.

Each input message first goes through the assist node's own checks, per topic in the order
the recorder received them, as the node's subscriptions take them: the contract decoders'
field-level checks (``check_frame``, ``checked_named_values`` + ``reaction_from_values``,
``force_from_fields``, ``pose_from_fields``, ``authority_from_fields`` in ``pcrc_msgs_py``) and
the stamp checks every node applies (:class:`~pcrc_nodes.core.jexo.inputs.AssistInputs`: a
stamp not after the topic's last accepted one), the very functions the node calls; what they reject is
left out and counted by ``input.reason`` as the node counts it (:class:`JexoInputs`,
``replay_series(...)["rejected"]``, ``pcrc report``). A reaction's kind is its ``kind`` value,
as the node reads it (``header.frame_id`` only names it for a reader).

The accepted inputs (the grip publisher's frames, the reaction node's events, the arbiter's
decisions, the laser pose and F_H) are fed in model-time order: events and decisions take
effect from their stamps plus the rules' delays, so this is what the live node did whenever
they reached it in time. The expectations beside each bag are the authority changes the live
rules published on ``pcrc/authority`` (stamp, new authority, rule); a replay must give the
same changes, each within ``SLACK_S`` (the recorder and the assist node may receive a message
a tick apart).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import yaml

from pcrc_nodes.bags.expect import CheckResult
from pcrc_nodes.bags.jexo_events import (
    EV_ARBITER,
    EV_FRAME,
    EV_POSE,
    EV_REACTION,
    EV_SUM,
    EV_WRENCH,
    FRAME_SHAPE,
    FRAME_SIZE,
    INPUTS,
    NAMESPACE,
    ORDER,
    Event,
    JexoInputs,
    contract_name,
    event_kind,
    header_stamp,
)
from pcrc_nodes.core.model.control import Authority

if TYPE_CHECKING:
    from pcrc_nodes.bags.live import LiveResult

__all__ = [
    "INPUTS",
    "JEXO_SCENARIOS",
    "SLACK_S",
    "Decoder",
    "Event",
    "JexoInputs",
    "authority_changes",
    "check",
    "check_bag",
    "compare",
    "contract_name",
    "header_stamp",
    "logged",
    "messages",
    "read_inputs",
    "record",
    "record_scenario",
    "recorded_changes",
    "replay",
    "replay_series",
    "run_batch",
    "run_inputs",
    "scenario_table",
    "start_when_matched",
]

#: bag key -> (simulator scenario, seed, duration s)
JEXO_SCENARIOS: dict[str, tuple[str, int, float]] = {
    "jexo_guided": ("guided", 3, 15.0),
    "jexo_disturbance": ("disturbance", 4, 20.0),
    "jexo_path_change": ("path_change", 5, 20.0),
    "jexo_mixed": ("mixed", 15, 22.0),
}
RECORDED = (
    *INPUTS,
    "grip/sum",
    "grip/tare_sum",
    "jexo/guidance/applied",
    "jexo/guidance",
    "jexo/sim/injected",
    "pcrc/authority",
    "pcrc/robot_in_control",
    "pcrc/signals",
    "pcrc/performance",
    "pcrc/confidence",
    "pcrc/control_value",
)
SLACK_S = 0.05
#: ``fast``: the fields the replay reads, straight from the MCAP file's CDR bytes;
#: ``full``: every message built by rosbags (the reference)
Decoder = Literal["fast", "full"]
#: x real time the bags are recorded at: the cell's ten processes keep up on a loaded
#: two-core machine (the stamps are model time, so the bag does not depend on it)
RECORD_RATE = 0.5
_NS = 1_000_000_000


def messages(bag: Path, topics: tuple[str, ...]) -> Iterator[tuple[str, Any]]:
    """(contract name, message built by rosbags) of ``topics``, in recorded order."""
    for name, _t, m in logged(bag, topics):
        yield name, m


def logged(
    bag: Path, topics: tuple[str, ...], *, prefer: str = "mcap"
) -> Iterator[tuple[str, int, Any]]:
    """(contract name, log time ns, message built by rosbags) of ``topics``, in recorded order
    (``prefer``: :func:`~pcrc_nodes.bags.io.opener.open_bag`'s)."""
    from pcrc_nodes.bags.damaged import damaged_bag
    from pcrc_nodes.bags.io.opener import open_bag

    opened = open_bag(bag, lambda t: contract_name(t, topics) in topics, prefer=prefer)
    with damaged_bag(bag):  # a message rosbags cannot build: one line naming the bag
        for rt, t, raw in opened.messages():
            yield contract_name(rt.topic, topics), t, opened.deserialize(raw, rt.msgtype)


def _inputs(bag: Path) -> JexoInputs:
    """The assist node's inputs decoded by rosbags, each through the node's checks
    (:class:`~pcrc_nodes.core.jexo.inputs.AssistInputs`, in log-time order per topic),
    the accepted ones sorted: a reaction by the time it was decided, everything else by its
    header stamp; at equal stamps by ``ORDER``, then as the recorder logged them."""
    from pcrc_msgs_py.authority import authority_from_fields
    from pcrc_msgs_py.errors import MessageError
    from pcrc_msgs_py.grip import check_frame, reaction_from_values, reaction_time_ns
    from pcrc_msgs_py.values import checked_named_values, force_from_fields, pose_from_fields
    from pcrc_nodes.core.jexo.inputs import (
        CONFIDENCE,
        GRIP_FRAME,
        HANDLEBAR,
        LASER_POSE,
        REACTION,
        AssistInputs,
    )

    inputs = AssistInputs()
    out: list[Event] = []
    for name, _log, m in logged(bag, ORDER, prefer="rosbags"):
        stamp = header_stamp(m)
        code = ORDER.index(name)
        value: Any
        if code == EV_SUM:
            vals = dict(zip(m.name, m.position, strict=True))
            value = float(vals["F_G"]) if "F_G" in vals else None
        elif code == EV_FRAME:
            data = m.data
            size = len(data)
            try:
                peak = int(data.max()) if size == FRAME_SIZE else 0
                check_frame(stamp, m.encoding, m.height, m.width, m.step, size, peak)
            except MessageError as e:
                inputs.reject(GRIP_FRAME, e.reason, e.detail)
                continue
            if not inputs.stamp(GRIP_FRAME, stamp):
                continue
            inputs.frame(stamp)
            value = np.frombuffer(bytes(data), dtype=np.uint8).reshape(FRAME_SHAPE)
        elif code == EV_REACTION:
            try:
                values = checked_named_values(
                    stamp,
                    tuple(m.name),
                    tuple(m.position.tolist()),
                    tuple(m.velocity.tolist()),
                    tuple(m.effort.tolist()),
                    str(m.header.frame_id),
                )
            except MessageError as e:
                inputs.reject(REACTION, e.reason, e.detail)
                continue
            if not inputs.stamp(REACTION, stamp):
                continue
            try:
                r = reaction_from_values(values)
            except MessageError as e:
                inputs.reject(REACTION, e.reason, e.detail)
                continue
            inputs.reaction()
            stamp = reaction_time_ns(r)
            value = event_kind(r.kind)
        elif code == EV_ARBITER:
            st = m.status[0] if len(m.status) == 1 else None
            try:
                a = authority_from_fields(
                    stamp,
                    len(m.status),
                    "" if st is None else str(st.name),
                    "" if st is None else str(st.message),
                    "" if st is None else str(st.hardware_id),
                    {} if st is None else {v.key: v.value for v in st.values},
                )
            except MessageError as e:
                inputs.reject(CONFIDENCE, e.reason, e.detail)
                continue
            inputs.confidence()
            value = (a.authority, a.reason)
        elif code == EV_POSE:
            p, o = m.pose.position, m.pose.orientation
            try:
                pose_from_fields(stamp, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w))
            except MessageError as e:
                inputs.reject(LASER_POSE, e.reason, e.detail)
                continue
            if not inputs.stamp(LASER_POSE, stamp):
                continue
            value = (float(p.x), float(p.y))
        else:
            f = m.wrench.force
            try:
                force_from_fields(stamp, (f.x, f.y, f.z))
            except MessageError as e:
                inputs.reject(HANDLEBAR, e.reason, e.detail)
                continue
            if not inputs.stamp(HANDLEBAR, stamp):
                continue
            inputs.force(stamp)
            value = (float(f.x), float(f.y), float(f.z), float(np.hypot(f.x, f.y)))
        out.append((stamp, code, value))
    out.sort(key=lambda x: (x[0], x[1]))
    return JexoInputs(out, inputs.counts)


def read_inputs(bag: Path, *, decoder: Decoder = "fast") -> JexoInputs:
    """The assist node's recorded inputs of ``bag`` as replay events, sorted, with what the
    node's checks rejected (:class:`JexoInputs`).

    ``decoder="fast"`` reads the MCAP file itself and only the fields the pipeline needs,
    straight from the CDR bytes (:mod:`pcrc_nodes.bags.jexo_fast`); ``"full"`` builds every
    message with rosbags. Both give the same events (a test pins it on every shipped bag);
    the fast one hands a bag it cannot read (not MCAP, big-endian CDR) to the full one, and
    rejects a message that is not CDR with an InputError naming it; a message the live node
    would reject (a repeated stamp, a NaN, a wrong shape or kind) is left out and counted."""
    if decoder == "fast":
        from pcrc_nodes.bags.jexo_fast import fast_inputs

        events = fast_inputs(bag)
        if events is not None:
            return events
    return _inputs(bag)


def replay_series(bag: Path, *, decoder: Decoder = "fast") -> dict[str, Any]:
    """Replay the assist node's recorded inputs (:func:`read_inputs`) through the pipeline in
    model-time order (events and decisions take effect by their stamps plus the rules'
    delays, so this is what the live node did whenever they reached it in time); per tick t,
    authority, reason, and the recorded F_H and F_G (grip/sum) for figures; ``rejected``:
    the inputs the node's checks rejected, by ``input.reason``. Computed at once
    (:func:`run_batch`), which gives :func:`run_inputs`' values."""
    inputs = read_inputs(bag, decoder=decoder)
    return {**run_batch(inputs.events), "rejected": inputs.rejected}


def run_batch(events: list[Event]) -> dict[str, Any]:
    """:func:`run_inputs`' series, the same values computed at once
    (:func:`~pcrc_nodes.core.jexo.batch.replay_decisions`: only the rules' state machine runs
    tick by tick); a test pins it equal to :func:`run_inputs`, the reference, on every shipped
    bag. Frames that are not uint8 go the reference's way."""
    from pcrc_nodes.core.jexo.assist import AssistPipeline, confidence_decision
    from pcrc_nodes.core.jexo.batch import Column, Frames, replay_decisions
    from pcrc_nodes.core.jexo.guidance import nearest_distances

    if not events:
        return run_inputs(events)
    stamps, codes, values = zip(*events, strict=True)
    code = np.fromiter(codes, dtype=np.int64, count=len(codes))
    at = {c: np.flatnonzero(code == c) for c in range(len(ORDER))}
    rows = {c: at[c].tolist() for c in at}
    vals = {c: list(map(values.__getitem__, rows[c])) for c in at}
    times = {  # model time as the pipeline takes it (stamp / 1e9 in Python: correctly rounded)
        c: [stamps[i] / _NS for i in rows[c]]
        for c in (EV_WRENCH, EV_FRAME, EV_REACTION, EV_ARBITER)
    }
    frames = vals[EV_FRAME]
    if any(not isinstance(f, np.ndarray) or f.dtype != np.uint8 for f in frames):
        return run_inputs(events)
    cells = (
        np.stack(frames).reshape(len(frames), -1) if frames else np.zeros((0, 1), dtype=np.uint8)
    )
    lines = AssistPipeline().guide.lines
    poses = np.array(vals[EV_POSE], dtype=np.float64).reshape(-1, 2)
    near = nearest_distances(lines, poses[:, 0], poses[:, 1])
    decided = replay_decisions(
        Column(at[EV_WRENCH], times[EV_WRENCH], vals[EV_WRENCH]),
        Column(at[EV_POSE], [], near),
        Frames(at[EV_FRAME], times[EV_FRAME], cells),
        Column(at[EV_REACTION], times[EV_REACTION], vals[EV_REACTION]),
        Column(
            at[EV_ARBITER],
            times[EV_ARBITER],
            [confidence_decision(v[0], v[1]) for v in vals[EV_ARBITER]],
        ),
    )
    # F_G: the newest grip/sum value before each tick (0 before the first)
    sums = [k for k, v in enumerate(vals[EV_SUM]) if v is not None]
    sum_at = at[EV_SUM][sums]
    sum_v = [0.0, *(vals[EV_SUM][k] for k in sums)]
    ticks = [i for i, _ in decided]
    newest = (np.searchsorted(sum_at, at[EV_WRENCH][ticks])).tolist()
    t_w, v_w = times[EV_WRENCH], vals[EV_WRENCH]
    return {
        "t": [t_w[i] for i in ticks],
        "authority": [_VALUE[d.authority] for _, d in decided],
        "reason": [d.reason for _, d in decided],
        "f_h": [v_w[i][3] for i in ticks],
        "f_g": [sum_v[k] for k in newest],
    }


#: an authority's value by member (a dict lookup: cheaper than ``.value`` per tick)
_VALUE = {a: a.value for a in Authority}


def run_inputs(events: list[Event]) -> dict[str, Any]:
    """The inputs through one :class:`AssistPipeline`, one message at a time, as the assist
    node feeds it: the reference :func:`run_batch` is pinned to."""
    from pcrc_nodes.core.jexo.assist import AssistPipeline, confidence_decision

    cell = AssistPipeline()
    # every laser point's |D| to each path at once (the same values the ticks would compute)
    xs = [v[0] for _, c, v in events if c == EV_POSE]
    ys = [v[1] for _, c, v in events if c == EV_POSE]
    near = iter(
        list(
            zip(
                *(line.distances(np.array(xs), np.array(ys)) for line in cell.guide.lines),
                strict=True,
            )
        )
        if xs
        else []
    )
    ts: list[float] = []
    authority: list[str] = []
    reason: list[str] = []
    f_h: list[float] = []
    f_g: list[float] = []
    fg = 0.0
    for stamp, code, v in events:
        t = stamp / _NS
        if code == EV_WRENCH:
            tick = cell.on_force(t, v[:3])
            if tick is None:
                continue
            ts.append(t)
            authority.append(tick.decision.authority.value)
            reason.append(tick.decision.reason)
            f_h.append(v[3])
            f_g.append(fg)
        elif code == EV_POSE:
            cell.on_pose(v[0], v[1], next(near))
        elif code == EV_FRAME:
            cell.on_frame(t, v)
        elif code == EV_SUM:
            fg = fg if v is None else v
        elif code == EV_REACTION:
            cell.on_reaction(v, t)
        else:
            cell.on_confidence(t, confidence_decision(v[0], v[1]))
    return {"t": ts, "authority": authority, "reason": reason, "f_h": f_h, "f_g": f_g}


def authority_changes(ts: list[float], auth: list[str], reasons: list[str]) -> list[dict[str, Any]]:
    out = []
    prev = None
    for t, a, r in zip(ts, auth, reasons, strict=True):
        if a != prev:
            out.append({"t": round(t, 6), "to": a, "rule": r.split(":")[0]})
            prev = a
    return out


def replay(bag: Path) -> list[dict[str, Any]]:
    """The authority changes a replay of the bag's inputs gives."""
    s = replay_series(bag)
    return authority_changes(s["t"], s["authority"], s["reason"])


def recorded_changes(bag: Path) -> list[dict[str, Any]]:
    """The authority changes the live rules published (from ``pcrc/authority``)."""
    from pcrc_msgs_py.authority import STATUS_NAME

    ts, auth, reasons = [], [], []
    for _, m in messages(bag, ("pcrc/authority",)):
        st = m.status[0]
        if st.name != STATUS_NAME:
            continue
        kv = {v.key: v.value for v in st.values}
        ts.append(header_stamp(m) / _NS)
        auth.append(str(st.message))
        reasons.append(kv.get("reason", ""))
    order = np.argsort(ts, kind="stable")
    return authority_changes(
        [ts[i] for i in order], [auth[i] for i in order], [reasons[i] for i in order]
    )


def check(bag: Path, expected: dict[str, Any]) -> list[str]:
    """Differences between a replay of ``bag`` and ``expected`` (empty when they agree)."""
    return compare(replay_series(bag), expected)


def compare(series: dict[str, Any], expected: dict[str, Any]) -> list[str]:
    """Differences between a replayed series and ``expected`` (empty when they agree)."""
    got = authority_changes(series["t"], series["authority"], series["reason"])
    exp = expected["authority_changes"]
    if len(got) != len(exp):
        return [f"{len(got)} authority changes, expected {len(exp)}: got {got}, expected {exp}"]
    return [
        f"change {g} differs from expected {e}"
        for g, e in zip(got, exp, strict=True)
        if g["to"] != e["to"] or g["rule"] != e["rule"] or abs(g["t"] - e["t"]) > SLACK_S
    ]


#: writer -> topic -> readers of the cell itself (jexo_assist with its namespace stripped)
_READERS = {
    "/jexo_simulator": {
        "/handlebar/wrench": 2,  # reaction node, assist
        "/jexo/grip/raw": 1,  # grip publisher
        "/jexo/laser/pose": 1,
        "/grip/tare_sum": 2,  # grip publisher, orientation
        "/jexo/guidance/applied": 0,
        "/jexo/sim/injected": 0,
    },
    "/grip_publisher": {"/grip/frame": 2},  # orientation, assist
    "/reaction_node": {"/grip/reaction": 1, "/pcrc/signals": 3},  # 2 trackers + itself (bm)
    "/jexo_assist": {"/pcrc/authority": 1, "/jexo/guidance/robot": 1, "/pcrc/signals": 3},
    "/tracker_a": {"/pcrc/performance": 1},
    "/tracker_grip": {"/pcrc/performance": 1},
    "/aggregator": {"/pcrc/confidence": 1},
    "/arbiter": {"/pcrc/arbiter/authority": 1, "/pcrc/control_value": 0},
}


def start_when_matched(
    sup: Any, logs: Path, listening: set[str], timeout: float = 90.0, namespace: str = ""
) -> None:
    """Wait (``timeout`` s at most) until every writer of the cell reports on /diagnostics
    that it matched its readers (the cell's own plus one on each topic in ``listening``, a
    recorder's or a test's), then call the simulator's ~/start (its ``start_paused``)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from std_srvs.srv import Trigger

    from pcrc_msgs_py.contract import MATCHED_KEY, qos_profile, topic
    from pcrc_nodes.tools.graph import ros_session

    ns = namespace.rstrip("/")
    want = {
        ns + node: {ns + t: n + (t.lstrip("/") in listening) for t, n in topics.items()}
        for node, topics in _READERS.items()
    }
    seen: dict[str, dict[str, int]] = {}

    def on_diag(arr: DiagnosticArray) -> None:
        for st in arr.status:
            m = {
                v.key[len(MATCHED_KEY) :]: int(v.value)
                for v in st.values
                if v.key.startswith(MATCHED_KEY)
            }
            seen[st.name] = m

    with ros_session("jexo_start") as s:
        s.node.create_subscription(
            DiagnosticArray, "/diagnostics", on_diag, qos_profile(topic("/diagnostics").qos)
        )
        client = s.node.create_client(Trigger, f"{ns}/jexo_simulator/start")
        deadline = time.monotonic() + timeout

        def ready() -> bool:
            return client.service_is_ready() and all(
                seen.get(node, {}).get(t, 0) >= n
                for node, ts in want.items()
                for t, n in ts.items()
            )

        while not ready():
            if time.monotonic() > deadline:
                raise TimeoutError(
                    f"writers not matched within {timeout:.0f} s: {seen}; logs in {logs}"
                )
            sup.poll()
            s.executor.spin_once(timeout_sec=0.05)
        future = client.call_async(Trigger.Request())
        while not future.done():
            if time.monotonic() > deadline:
                raise TimeoutError("jexo_simulator did not answer ~/start")
            s.executor.spin_once(timeout_sec=0.05)


def record(key: str, out_dir: Path, logs: Path) -> Path:
    """Run scenario ``key`` through the live cell, record it to ``out_dir/key`` and write
    ``out_dir/key.expect.yaml`` from the live authority changes; returns the bag."""
    import os

    from pcrc_nodes.launch.cell import load_cell
    from pcrc_nodes.launch.supervisor import Supervisor
    from pcrc_nodes.tools.bag_record import BagRecorder
    from pcrc_nodes.tools.domains import claimed_environment

    scenario, seed, duration = JEXO_SCENARIOS[key]
    cell, path = load_cell("jexo_assist")
    sim = {
        "scenario": scenario,
        "seed": seed,
        "duration": duration,
        "rate": RECORD_RATE,
        "min_subscribers": 3,  # the reaction node, the assist node and the recorder
        "wait_for_guidance": True,
        "start_paused": True,  # started once every recorded writer has matched its readers
    }
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, **sim}})
        if n.name == "jexo_simulator"
        else n
        for n in cell.nodes
    ]
    cell = cell.model_copy(update={"nodes": nodes, "namespace": NAMESPACE})
    bag = logs / key  # staged; replaces the shipped bag only once recorded
    with claimed_environment():
        rec = BagRecorder(bag, [f"{NAMESPACE}/{t}" for t in RECORDED], use_sim_time=False).start()
        sup = Supervisor(cell, path.parent, logs, env=dict(os.environ))
        sup.start()
        n_steps = round(duration / 0.01)
        try:
            start_when_matched(sup, logs, set(RECORDED), namespace=NAMESPACE)
            deadline = time.monotonic() + duration / RECORD_RATE * 3 + 60.0
            while rec.counts.get(f"{NAMESPACE}/handlebar/wrench", 0) < n_steps:
                if time.monotonic() > deadline:
                    raise TimeoutError(f"{key}: {rec.counts} after {duration * 3 + 60:.0f} s")
                sup.poll()
                time.sleep(0.2)
            time.sleep(0.5)
        finally:
            sup.stop()
            rec.stop()
    import shutil

    live = recorded_changes(bag)
    shutil.rmtree(out_dir / key, ignore_errors=True)
    shutil.move(str(bag), out_dir / key)
    bag = out_dir / key
    expect = {
        "scenario": key,
        "cell": "jexo_assist",
        "simulator": f"jexo/{scenario}",
        "seed": seed,
        "duration": duration,
        "authority_changes": live,
    }
    header = (
        "# Authority changes the live jexo_assist rules published (pcrc/authority), written by\n"
        "# `python -m pcrc_nodes.bags.jexo record`; a replay of the bag's inputs must give them.\n"
    )
    (out_dir / f"{key}.expect.yaml").write_text(header + yaml.safe_dump(expect, sort_keys=False))
    return bag


def scenario_table() -> dict[str, str]:
    """The Jexo scenarios (`pcrc_nodes.cell_kinds.JEXO`): key -> cell and simulator."""
    return {
        key: f"cell {'jexo_assist':22s} simulator jexo/{name} (seed {seed}, {duration} s)"
        for key, (name, seed, duration) in JEXO_SCENARIOS.items()
    }


def record_scenario(
    key: str, out: Path, _rate: float = RECORD_RATE, _seed: int = 0
) -> tuple[Path, LiveResult]:
    """`pcrc scenarios record` of a Jexo key: through the live cell at `RECORD_RATE` with its
    scenario's own seed (``rate`` and ``seed`` are the role-change scenarios')."""
    import tempfile

    from pcrc_nodes.bags.live import LiveResult
    from pcrc_nodes.launch.status import CellStatus

    t0 = time.monotonic()
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        bag = record(key, out, Path(tmp))
    changes = [(c["t"], c["to"], c["rule"]) for c in recorded_changes(bag)]
    return bag, LiveResult(bag, CellStatus(), changes, time.monotonic() - t0)


def check_bag(key: str, bags: Path) -> CheckResult:
    """A Jexo bag's replay against its expectations: its authority changes within `SLACK_S`."""
    from pcrc_nodes.core.config.safe_yaml import load_yaml

    t0 = time.perf_counter()
    exp = load_yaml(bags / f"{key}.expect.yaml", "expectations file")
    series = replay_series(bags / key)
    t = series["t"]
    return CheckResult(
        key, len(t), t[-1] - t[0] if t else 0.0, time.perf_counter() - t0, compare(series, exp)
    )


def main(argv: list[str] | None = None) -> int:
    """``python -m pcrc_nodes.bags.jexo record|check [KEY ...]``."""
    import sys
    import tempfile

    from pcrc_nodes.bags.expect import load_authority_expectations

    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] not in ("record", "check"):
        print("usage: python -m pcrc_nodes.bags.jexo record|check [KEY ...]", file=sys.stderr)
        return 2
    keys = args[1:] or list(JEXO_SCENARIOS)
    from pcrc_nodes.resources import bags_dir, share_dir

    root = bags_dir() or share_dir() / "bags"  # pcrc_nodes.bags.scenarios.BAGS (which imports this)
    bad = 0
    for key in keys:
        if args[0] == "record":
            with tempfile.TemporaryDirectory() as tmp:
                record(key, root, Path(tmp))
        exp = load_authority_expectations(root / f"{key}.expect.yaml")
        problems = check(root / key, exp)
        print(
            f"{key}: {len(exp['authority_changes'])} changes, "
            + ("ok" if not problems else "; ".join(problems))
        )
        bad += bool(problems)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
