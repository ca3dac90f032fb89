"""The robot-share message and its consumer: round trip, signature, and the authority's rules."""

from __future__ import annotations

import pytest

from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.share import (
    ShareConsumer,
    ShareMsg,
    share_from_diagnostic_array,
    share_to_diagnostic_array,
)

MS = 1_000_000
KEY = b"k" * 32
SRC = "/cell/arbiter"


def _m(seq: int, alpha: float, stamp: int | None = None, epoch: int = 5, source: str = SRC):
    return ShareMsg(
        stamp if stamp is not None else seq * 100, seq, source, alpha, 0.5, "ROBOT", epoch
    )


def test_round_trip_signed() -> None:
    """Encode (signed) then decode gives the same value and a signature."""
    m = _m(3, 0.25)
    back = share_from_diagnostic_array(share_to_diagnostic_array(m, KEY))
    assert back == m and back.sig


@pytest.mark.parametrize(
    ("field", "value", "reason"),
    [
        ("alpha", "1.5", "bad_alpha"),
        ("alpha", "nan", "bad_alpha"),
        ("scale", "0", "bad_scale"),
        ("authority", "BOTH", "bad_authority"),
        ("seq", "x", "bad_fields"),
    ],
)
def test_bad_fields_are_refused(field: str, value: str, reason: str) -> None:
    """Each malformed field is one MessageError with its reason."""
    arr = share_to_diagnostic_array(_m(1, 0.5))
    for kv in arr.status[0].values:
        if kv.key == field:
            kv.value = value
    with pytest.raises(MessageError) as e:
        share_from_diagnostic_array(arr)
    assert e.value.reason == reason


def test_keyed_consumer_accepts_only_valid_signatures() -> None:
    """Unsigned, wrongly signed and authority-signed messages are refused with a key."""
    c = ShareConsumer(source=SRC, key=KEY)
    assert c.offer(share_to_diagnostic_array(_m(1, 0.5)), 0) is None
    assert c.offer(share_to_diagnostic_array(_m(1, 0.5), b"x" * 32), 0) is None
    forged = share_to_diagnostic_array(_m(1, 0.5))
    auth_sig = (
        to_diagnostic_array(AuthorityMsg(100, 1, SRC, "ROBOT", 0.5, "ROBOT", "", 5), KEY)
        .status[0]
        .values[-1]
        .value
    )
    forged.status[0].values.append(type(forged.status[0].values[0])(key="sig", value=auth_sig))
    assert c.offer(forged, 0) is None
    assert c.rejected == {"unsigned": 1, "bad_signature": 2}
    assert c.offer(share_to_diagnostic_array(_m(1, 0.5), KEY), 0) is not None
    assert c.verdict(MS) == ("ok", 0.5, 0.5)


def test_order_timeout_and_conflict() -> None:
    """The authority's rules: in order only; silence -> timeout; another alpha under the same
    sequence -> conflict (alpha 1) for a timeout; the source checked."""
    c = ShareConsumer(source=SRC, timeout_ns=500 * MS, key=KEY)
    assert c.verdict(0).state == "none"
    assert c.offer(share_to_diagnostic_array(_m(1, 0.2), KEY), 0)
    assert c.offer(share_to_diagnostic_array(_m(2, 0.3), KEY), 100 * MS)
    assert c.offer(share_to_diagnostic_array(_m(2, 0.3), KEY), 110 * MS) is None  # repeated
    assert c.verdict(120 * MS) == ("ok", 0.3, 0.5)
    assert c.offer(share_to_diagnostic_array(_m(2, 0.0), KEY), 150 * MS) is None  # conflict
    assert c.verdict(160 * MS) == ("conflict", 1.0, 0.5)
    assert c.offer(share_to_diagnostic_array(_m(3, 0.3, source="/x"), KEY), 170 * MS) is None
    assert c.offer(share_to_diagnostic_array(_m(3, 0.3), KEY), 200 * MS)
    assert c.verdict(600 * MS).state == "conflict"  # within a timeout of the contradiction
    assert c.verdict(651 * MS) == ("ok", 0.3, 0.5)
    assert c.verdict(701 * MS).state == "timeout"
    assert not c.verdict(701 * MS).valid
    assert c.rejected == {"repeated": 1, "conflicting": 1, "wrong_source": 1}
    # a restarted arbiter: a newer epoch starts its sequence again
    assert c.offer(share_to_diagnostic_array(_m(1, 0.9, stamp=5, epoch=6), KEY), 800 * MS)
