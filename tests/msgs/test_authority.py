"""Authority messages and the consumer's integrity checks."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_msgs_py.authority import (
    BOOL_CDR,
    KEY_FILE_ENV,
    AuthorityConsumer,
    AuthorityMsg,
    KeyFileError,
    authority_cdr,
    from_diagnostic_array,
    key_file_from,
    load_key,
    load_key_from,
    to_diagnostic_array,
)

MS = 1_000_000


def _msg(seq: int, stamp: int, authority: str = "HUMAN", source: str = "/cell/arbiter"):
    return to_diagnostic_array(
        AuthorityMsg(stamp, seq, source, authority, 12.5, authority, "model")
    )


def test_round_trip() -> None:
    """Encode then decode gives the same decision."""
    m = AuthorityMsg(123, 7, "/a", "ROBOT", -3.25, "ROBOT", "model: Omega < 0")
    assert from_diagnostic_array(to_diagnostic_array(m)) == m


def test_consumer_rejects_repeated_old_and_out_of_order() -> None:
    """Only increasing sequence numbers with non-decreasing stamps are accepted."""
    c = AuthorityConsumer(source="/cell/arbiter")
    assert c.offer(_msg(1, 100), 0) is not None
    assert c.offer(_msg(1, 100), 1) is None
    assert c.offer(_msg(0, 100), 2) is None
    assert c.offer(_msg(2, 50), 3) is None
    assert c.offer(_msg(3, 100, source="/intruder"), 4) is None
    assert c.offer(_msg(3, 200), 5) is not None
    assert c.rejected == {"repeated": 1, "out_of_order": 1, "old_stamp": 1, "wrong_source": 1}
    assert c.accepted == 2


def test_consumer_times_out_to_robot() -> None:
    """A silent arbiter leaves the consumer with the robot in control."""
    c = AuthorityConsumer(timeout_ns=500 * MS)
    assert c.robot_in_control(0)
    c.offer(_msg(1, 100), 0)
    assert not c.robot_in_control(499 * MS)
    assert c.robot_in_control(501 * MS)


def test_consumer_rejects_garbage() -> None:
    """A message that is not an authority decision is counted, not obeyed."""
    arr = _msg(1, 1)
    arr.status[0].message = "MAYBE"
    c = AuthorityConsumer()
    assert c.offer(arr, 0) is None
    assert c.rejected == {"bad_authority": 1}
    assert c.robot_in_control(0)


# ------------------------------------------------- authentication and forgery (issue 14)

KEY = b"0123456789abcdef-cell-key"
SRC = "/anbot/arbiter"
NOW_WALL = 1_800_000_000 * 1_000_000_000  # the consumer's system clock in these tests
EPOCH = NOW_WALL - 60 * 1_000_000_000  # the genuine arbiter started a minute ago


def _a(seq: int, stamp: int, authority: str = "ROBOT", epoch: int = EPOCH) -> AuthorityMsg:
    return AuthorityMsg(stamp, seq, SRC, authority, 1.0, authority, "model", epoch)


def _consumer(key: bytes | None = None) -> AuthorityConsumer:
    return AuthorityConsumer(source=SRC, timeout_ns=500 * MS, key=key, wall_ns=lambda: NOW_WALL)


def _forgery() -> AuthorityMsg:
    """The probe's forgery: HUMAN, epoch 2**62, under the arbiter's name."""
    return AuthorityMsg(10, 1, SRC, "HUMAN", 50.0, "HUMAN", "forged", 2**62)


def test_signed_round_trip_keeps_the_layout_echoable() -> None:
    """A signed message is the same DiagnosticArray with one more value, sig (64 hex)."""
    arr = to_diagnostic_array(_a(1, 100), KEY)
    kv = {v.key: v.value for v in arr.status[0].values}
    assert list(kv) == ["seq", "Omega", "model", "reason", "epoch", "sig"]
    assert len(kv["sig"]) == 64 and int(kv["sig"], 16) >= 0
    back = from_diagnostic_array(arr)
    assert back == _a(1, 100) and back.sig == kv["sig"]


def test_keyed_consumer_rejects_unsigned_and_wrongly_signed() -> None:
    """With a key: unsigned, other-key and tampered messages are rejected and counted."""
    c = _consumer(KEY)
    assert c.offer(to_diagnostic_array(_a(1, 100)), 0) is None
    assert c.offer(to_diagnostic_array(_a(1, 100), b"another-key-0123456789"), 1) is None
    tampered = to_diagnostic_array(_a(2, 200, "ROBOT"), KEY)
    tampered.status[0].message = "HUMAN"  # the decision is covered by the signature
    assert c.offer(tampered, 2) is None
    assert c.offer(to_diagnostic_array(_a(3, 300, "HUMAN"), KEY), 3) is not None
    assert c.rejected == {"unsigned": 1, "bad_signature": 2}
    assert not c.robot_in_control(4)


def test_the_probes_forgery_is_rejected_with_a_key() -> None:
    """HUMAN / epoch 2**62 / the arbiter's name: unsigned, so never obeyed; the genuine
    signed stream goes on being accepted."""
    c = _consumer(KEY)
    assert c.offer(to_diagnostic_array(_a(1, 100, "HUMAN"), KEY), 0) is not None
    assert c.offer(to_diagnostic_array(_forgery()), 10 * MS) is None
    forged_signed = to_diagnostic_array(_forgery(), b"guessed-key-0123456789")
    assert c.offer(forged_signed, 20 * MS) is None
    for i in range(2, 20):
        assert c.offer(to_diagnostic_array(_a(i, i * 100, "HUMAN"), KEY), i * 100 * MS)
    assert c.rejected == {"unsigned": 1, "bad_signature": 1}
    assert not c.robot_in_control(1900 * MS)


def test_the_probes_forgery_cannot_lock_out_the_genuine_arbiter_without_a_key() -> None:
    """Without a key the far-future epoch is implausible and rejected; every genuine message
    after it is accepted (the probe saw 747 rejected as old_epoch)."""
    c = _consumer()
    assert c.offer(to_diagnostic_array(_a(1, 100)), 0) is not None
    assert c.offer(to_diagnostic_array(_forgery()), 10 * MS) is None
    for i in range(2, 750):
        assert c.offer(to_diagnostic_array(_a(i, i * 100)), i * 100 * MS) is not None
    assert c.rejected == {"future_epoch": 1}
    assert c.accepted == 749


def test_a_plausible_forged_epoch_costs_a_stop_not_a_lockout() -> None:
    """A forged HUMAN with a believable newer epoch is accepted (no key), but the genuine
    stream contradicting it holds the robot in control, and the genuine arbiter is followed
    again once the forgery is older than the timeout."""
    c = _consumer()
    c.offer(to_diagnostic_array(_a(1, 100)), 0)
    forged = AuthorityMsg(150, 1, SRC, "HUMAN", 50.0, "HUMAN", "forged", NOW_WALL)
    assert c.offer(to_diagnostic_array(forged), 50 * MS) is not None
    t, seq, states = 100 * MS, 2, []
    while t <= 2000 * MS:
        c.offer(to_diagnostic_array(_a(seq, seq * 100)), t)
        states.append((t, c.state(t)))
        t, seq = t + 100 * MS, seq + 1
    assert all(s != "HUMAN" for _, s in states)  # robot in control throughout
    assert c.rejected["old_epoch"] == 5  # 100..500 ms: within the forgery's timeout
    assert c.last is not None and c.last.epoch == EPOCH  # the genuine arbiter again
    back = next(t for t, s in states if s == "ROBOT")
    assert back <= 50 * MS + 2 * 500 * MS + 100 * MS  # two timeouts and one genuine period


def test_a_forged_sequence_jump_cannot_lock_out_the_genuine_arbiter() -> None:
    """Same epoch, seq far ahead, HUMAN: the genuine seq then looks out of order, which is
    a contradiction (robot in control) and lasts only until the genuine stream has gone on
    for a timeout with the forgery silent."""
    c = _consumer()
    c.offer(to_diagnostic_array(_a(1, 100, "HUMAN")), 0)
    assert c.offer(to_diagnostic_array(_a(2**40, 2**50, "HUMAN")), 50 * MS) is not None
    human_after = []
    for i in range(2, 30):
        t = i * 100 * MS
        c.offer(to_diagnostic_array(_a(i, i * 100, "HUMAN")), t)
        human_after.append(not c.robot_in_control(t))
    # 200..600 ms: the genuine stream is followed once it has gone on in order for a timeout
    # (600 ms) while the forgery is silent
    assert c.rejected["out_of_order"] == 5
    # robot in control until 600 ms (the last contradiction) + 500 ms, then genuine again
    assert not any(human_after[:10]) and all(human_after[10:])


def test_a_dead_arbiters_late_messages_never_come_back() -> None:
    """After the arbiter falls silent, a duplicate or a late older message (delayed on the
    network) is never obeyed, however long after: only a stream going on in order is."""
    c = _consumer()
    human = [to_diagnostic_array(_a(i, i * 100, "HUMAN")) for i in range(1, 6)]
    for i, arr in enumerate(human):
        c.offer(arr, i * 100 * MS)
    assert not c.robot_in_control(450 * MS)
    assert c.offer(human[-1], 2000 * MS) is None  # a duplicate, 1.6 s late
    assert c.offer(human[2], 2100 * MS) is None  # an older one, late
    assert c.offer(human[3], 2200 * MS) is None
    assert all(c.robot_in_control(t * MS) for t in (2000, 2100, 2200, 2300, 3000))
    assert c.rejected == {"repeated": 1, "out_of_order": 2}


def test_a_duplicate_delivery_is_not_a_contradiction() -> None:
    """The same message twice (a transient-local re-delivery) is counted but changes nothing."""
    c = _consumer()
    arr = to_diagnostic_array(_a(1, 100, "HUMAN"))
    c.offer(arr, 0)
    assert c.offer(arr, 10 * MS) is None
    assert c.rejected == {"repeated": 1} and c.conflicts == 0
    assert not c.robot_in_control(20 * MS)


def test_keyed_consumer_follows_a_new_epoch_and_refuses_replays_after_the_timeout() -> None:
    """With a key the order stays strict after a silence: a replayed old signed HUMAN is
    refused, a restarted (newer-epoch) arbiter is followed."""
    c = _consumer(KEY)
    old_human = to_diagnostic_array(_a(7, 700, "HUMAN"), KEY)
    c.offer(old_human, 0)
    c.offer(to_diagnostic_array(_a(8, 800, "ROBOT"), KEY), 100 * MS)
    assert c.offer(old_human, 5000 * MS) is None  # replayed after the arbiter died
    assert c.robot_in_control(5000 * MS)
    assert c.offer(to_diagnostic_array(_a(1, 0, "ROBOT", epoch=EPOCH + 1), KEY), 6000 * MS)
    assert c.offer(to_diagnostic_array(_a(2, 100, "HUMAN", epoch=EPOCH + 1), KEY), 6100 * MS)
    assert c.state(6200 * MS) == "HUMAN"  # the replay's contradiction has expired


def test_future_epoch_rejected_against_the_system_clock() -> None:
    """An epoch more than the tolerance (10 s) ahead of the consumer's clock is refused."""
    c = AuthorityConsumer(source=SRC)  # the real system clock
    soon = time.time_ns() + 5 * 1_000_000_000
    late = time.time_ns() + 60 * 1_000_000_000
    assert c.offer(to_diagnostic_array(_a(1, 1, epoch=late)), 0) is None
    assert c.offer(to_diagnostic_array(_a(1, 1, epoch=soon)), 0) is not None
    assert c.rejected == {"future_epoch": 1}


@settings(max_examples=300, deadline=None)
@given(
    at=st.integers(0, 40),
    seq=st.one_of(st.integers(0, 60), st.integers(0, 2**62)),
    stamp=st.one_of(st.integers(0, 6000), st.integers(0, 2**62)),
    epoch=st.one_of(st.integers(0, NOW_WALL + 20 * 10**9), st.just(EPOCH), st.integers(0, 2**62)),
    authority=st.sampled_from(["HUMAN", "ROBOT"]),
)
def test_no_single_forged_message_locks_out_the_genuine_arbiter(
    at: int, seq: int, stamp: int, epoch: int, authority: str
) -> None:
    """Whatever one forged message says and whenever it comes (no key), the genuine 10 Hz
    stream is obeyed again within two timeouts, and HUMAN is obeyed only where the forgery
    itself said so and nothing contradicted it yet (at most one genuine period)."""
    c = _consumer()
    forged = to_diagnostic_array(
        AuthorityMsg(stamp, seq, SRC, authority, 0.0, authority, "f", epoch)
    )
    human_from_forgery_ns = 0
    for i in range(1, 60):
        t = i * 100 * MS
        if i == at:
            c.offer(forged, t - 50 * MS)
            if authority == "HUMAN" and not c.robot_in_control(t - 50 * MS):
                human_from_forgery_ns = 50 * MS  # obeyed until the next genuine message
        c.offer(to_diagnostic_array(_a(i, i * 100, "ROBOT")), t)
        assert c.robot_in_control(t)  # the genuine stream says ROBOT; never HUMAN after it
    assert c.last is not None and c.last.epoch == EPOCH and c.last.seq == 59
    assert human_from_forgery_ns <= 100 * MS


def test_load_key_errors_are_one_clear_line(tmp_path: Path) -> None:
    """Missing, directory, too short and world-readable key files are refused, naming the
    file and the fix."""
    with pytest.raises(KeyFileError, match="cannot read"):
        load_key(tmp_path / "missing")
    with pytest.raises(KeyFileError, match="not a regular file"):
        load_key(tmp_path)
    short = tmp_path / "short"
    short.write_bytes(b"abc\n")
    short.chmod(0o600)
    with pytest.raises(KeyFileError, match="at least 16"):
        load_key(short)
    loose = tmp_path / "loose"
    loose.write_bytes(KEY)
    loose.chmod(0o644)
    with pytest.raises(KeyFileError, match="chmod 600"):
        load_key(loose)
    good = tmp_path / "good"
    good.write_bytes(KEY + b"\n")
    good.chmod(0o600)
    assert load_key(good) == KEY


def test_key_file_from_parameter_then_environment(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The parameter wins; else $PCRC_AUTHORITY_KEY_FILE; else no key."""
    monkeypatch.delenv(KEY_FILE_ENV, raising=False)
    assert key_file_from("") == "" and load_key_from("") is None
    f = tmp_path / "k"
    f.write_bytes(KEY)
    f.chmod(0o600)
    monkeypatch.setenv(KEY_FILE_ENV, str(f))
    assert key_file_from("") == str(f) and load_key_from("") == KEY
    assert key_file_from("/other") == "/other"


def test_signed_switch_messages_verify_and_replays_are_refused() -> None:
    """A signed Joy passes once; unsigned, other-key, tampered and replayed ones are refused
    with a countable reason."""
    from pcrc_msgs_py.authority import SwitchVerifier, sign_joy
    from pcrc_msgs_py.drivers import joy_msg
    from pcrc_msgs_py.errors import MessageError

    v = SwitchVerifier(KEY)
    released = sign_joy(joy_msg(1_000, [0, 0, 1, 0]), KEY)
    assert released.header.frame_id.startswith("#hmac-sha256=")
    v.check(released)
    reasons = []
    tampered = sign_joy(joy_msg(3_000, [1, 0, 1, 0]), KEY)
    tampered.buttons = [0, 0, 1, 0]
    for m in (
        joy_msg(2_000, [0, 0, 1, 0]),
        sign_joy(joy_msg(2_000, [0, 0, 1, 0]), b"another-key-0123456789"),
        tampered,
        released,  # a recorded 'released' replayed
    ):
        with pytest.raises(MessageError) as e:
            v.check(m)
        reasons.append(e.value.reason)
    assert reasons == ["unsigned", "bad_signature", "bad_signature", "replayed"]
    v.check(sign_joy(joy_msg(4_000, [1, 0, 1, 0]), KEY))


def test_two_stray_old_epoch_messages_a_timeout_apart_are_not_a_rival_stream() -> None:
    """Hypothesis found it through the mux: after the genuine stream fell silent, two old-epoch
    HUMAN messages 0.5 s apart were followed as a 'rival stream'; a rival must keep going."""
    c = AuthorityConsumer(source="/a", timeout_ns=500_000_000)
    epoch = 10**18
    genuine = AuthorityMsg(1, 1, "/a", "HUMAN", 1.0, "HUMAN", "", epoch)
    assert c.offer(to_diagnostic_array(genuine), 0) is not None
    stray = [AuthorityMsg(2 + k, 2 + k, "/a", "HUMAN", 0.0, "HUMAN", "", epoch - 1) for k in (0, 1)]
    assert c.offer(to_diagnostic_array(stray[0]), 0) is None
    assert c.offer(to_diagnostic_array(stray[1]), 500_000_001) is None
    assert c.robot_in_control(500_000_001)


_text = st.text(
    st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12
)


@settings(max_examples=300, deadline=None)
@given(
    st.integers(0, 2**31 * 10**9 - 1),
    st.integers(0, 2**62),
    _text,
    st.sampled_from(["HUMAN", "ROBOT"]),
    st.floats(allow_nan=False),
    _text,
    st.integers(0, 2**63),
    st.sampled_from([None, b"k" * 16]),
)
def test_authority_cdr_is_what_rclpy_serializes(
    stamp: int,
    seq: int,
    source: str,
    authority: str,
    omega: float,
    reason: str,
    epoch: int,
    key: bytes | None,
) -> None:
    """authority_cdr(m, key) is the serialization of to_diagnostic_array(m, key): rclpy reads
    the same message, and its bytes differ only in the padding it leaves unset; rosbags
    writes every byte the same."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message, serialize_message
    from rosbags.typesys import Stores, get_typestore

    m = AuthorityMsg(stamp, seq, source, authority, omega, authority, reason, epoch)
    mine = authority_cdr(m, key)
    msg = to_diagnostic_array(m, key)
    assert deserialize_message(mine, DiagnosticArray) == msg
    theirs = serialize_message(msg)
    assert len(theirs) >= len(mine)
    assert all(mine[i] == 0 for i in range(len(mine)) if mine[i] != theirs[i])
    ts = get_typestore(Stores.ROS2_JAZZY)
    t = ts.types
    st_ = msg.header.stamp
    ref = t["diagnostic_msgs/msg/DiagnosticArray"](
        header=t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=st_.sec, nanosec=st_.nanosec), frame_id=""
        ),
        status=[
            t["diagnostic_msgs/msg/DiagnosticStatus"](
                level=ord(msg.status[0].level),
                name=msg.status[0].name,
                message=msg.status[0].message,
                hardware_id=msg.status[0].hardware_id,
                values=[
                    t["diagnostic_msgs/msg/KeyValue"](key=kv.key, value=kv.value)
                    for kv in msg.status[0].values
                ],
            )
        ],
    )
    assert mine == bytes(ts.serialize_cdr(ref, "diagnostic_msgs/msg/DiagnosticArray"))


def test_bool_cdr_is_what_rclpy_serializes() -> None:
    """The robot-in-control lock's bytes deserialize to the Bool they stand for."""
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Bool

    for value, raw in BOOL_CDR.items():
        assert deserialize_message(raw, Bool) == Bool(data=value)
        assert len(raw) == 5  # what a typed publisher puts on the wire (no trailing padding)
