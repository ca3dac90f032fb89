"""DDS-Security: the Fast DDS in the PyPI wheels is built without it. The evidence, pinned:
the library rclpy actually loads has no security plugins; ROS 2 security in Enforce mode fails
closed (no node starts); Permissive mode silently runs unsecured; and on an open domain any
participant can publish ``pcrc/authority`` under the arbiter's name, so the network itself must
be closed (see the README's deployment guidance)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from pcrc_msgs_py.authority import AuthorityConsumer, AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.nodes.common import steady_ns
from tests.helpers.dds import claim_domain, subprocess_env

#: rclpy creates a node (so the middleware is loaded) and reports the outcome and which Fast
#: DDS and rmw libraries the process mapped
_PROBE = r"""
import json, sys, rclpy
from rclpy.context import Context
ctx = Context()
rclpy.init(args=["probe", "--ros-args", "--enclave", "/pcrc/arbiter"], context=ctx)
out = {"created": False, "error": ""}
try:
    rclpy.create_node("probe", context=ctx).destroy_node()
    out["created"] = True
except Exception as e:
    out["error"] = str(e)
libs = sorted({l.split()[-1] for l in open("/proc/self/maps") if ".so" in l})
out["libs"] = [p for p in libs if "fastrtps" in p or "fastdds" in p]
print(json.dumps(out))
rclpy.try_shutdown(context=ctx)
"""

#: the file names a ROS 2 enclave must hold (rcl checks they exist before the middleware)
_ENCLAVE_FILES = (
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
)


def _probe(env_extra: dict[str, str]) -> dict[str, object]:
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        for k in ("ROS_SECURITY_ENABLE", "ROS_SECURITY_STRATEGY", "ROS_SECURITY_KEYSTORE"):
            env.pop(k, None)
        env.update(env_extra)
        res = subprocess.run(
            [sys.executable, "-c", _PROBE],
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
    line = [x for x in res.stdout.splitlines() if x.startswith("{")]
    assert line, res.stderr
    return json.loads(line[-1])  # type: ignore[no-any-return]


def _keystore(tmp: Path) -> Path:
    enclave = tmp / "keystore" / "enclaves" / "pcrc" / "arbiter"
    enclave.mkdir(parents=True)
    for f in _ENCLAVE_FILES:
        (enclave / f).write_text("placeholder\n")
    return tmp / "keystore"


@pytest.fixture(scope="module")
def loaded() -> dict[str, object]:
    """A plain (unsecured) node's probe: which middleware libraries rclpy loads."""
    return _probe({})


def test_the_loaded_fast_dds_has_no_security_plugins(loaded: dict[str, object]) -> None:
    """The libfastrtps rclpy maps has none of the builtin security plugins (PKI-DH,
    AES-GCM-GMAC, Access-Permissions) and says security is disabled; the rmw says so too."""
    assert loaded["created"] is True
    libs = [Path(p) for p in loaded["libs"]]  # type: ignore[union-attr]
    fast = [p for p in libs if p.name.startswith("libfastrtps")]
    rmw = [p for p in libs if p.name.startswith("librmw_fastrtps_shared_cpp")]
    assert fast and rmw, libs
    data = fast[0].read_bytes()
    for plugin in (b"builtin.PKI-DH", b"builtin.AES-GCM-GMAC", b"builtin.Access-Permissions"):
        assert plugin not in data, plugin
    assert b"dds.sec.auth.plugin" not in data
    assert b"PID_IDENTITY_TOKEN but security is disabled" in data
    assert b"doesn't have the security libraries" in rmw[0].read_bytes()
    print(f"{fast[0]}: {len(data)} bytes, no DDS-Security plugins (built with SECURITY=OFF)")


@pytest.mark.dds
def test_enforce_mode_fails_closed(tmp_path: Path) -> None:
    """ROS_SECURITY_ENABLE + Enforce with an enclave in place: rcl finds the enclave, the
    middleware refuses to create the participant, so no node starts unsecured."""
    out = _probe(
        {
            "ROS_SECURITY_ENABLE": "true",
            "ROS_SECURITY_STRATEGY": "Enforce",
            "ROS_SECURITY_KEYSTORE": str(_keystore(tmp_path)),
        }
    )
    assert out["created"] is False
    assert "doesn't have the security libraries" in str(out["error"]), out


@pytest.mark.dds
def test_permissive_mode_without_keystore_runs_unsecured(tmp_path: Path) -> None:
    """The trap: Permissive with no enclave found starts the node without any security."""
    out = _probe(
        {
            "ROS_SECURITY_ENABLE": "true",
            "ROS_SECURITY_STRATEGY": "Permissive",
            "ROS_SECURITY_KEYSTORE": str(tmp_path / "missing"),
        }
    )
    assert out["created"] is True, out


@pytest.mark.dds
def test_an_unauthenticated_participant_can_impersonate_the_arbiter() -> None:
    """Without DDS-Security a second participant on the domain publishing under the arbiter's
    name, with a newer epoch, is accepted by the consumer: its checks catch stale and
    reordered messages, not forgeries; only a closed network keeps a forger out."""
    with claim_domain() as domain:
        ctxs = [Context(), Context()]
        for c in ctxs:
            rclpy.init(context=c, domain_id=domain)
        try:
            rogue = Node("rogue", context=ctxs[0])
            driver = Node("robot_driver", context=ctxs[1])
            qos = qos_profile(topic("pcrc/authority").qos)
            pub = rogue.create_publisher(DiagnosticArray, "/anbot/pcrc/authority", qos)
            consumer = AuthorityConsumer(source="/anbot/arbiter")
            consumer.offer(
                to_diagnostic_array(
                    AuthorityMsg(10, 5, "/anbot/arbiter", "ROBOT", -1.0, "ROBOT", "model", 1)
                ),
                steady_ns(),
            )
            driver.create_subscription(
                DiagnosticArray,
                "/anbot/pcrc/authority",
                lambda m: consumer.offer(m, steady_ns()),
                qos,
            )
            forged = AuthorityMsg(11, 1, "/anbot/arbiter", "HUMAN", 50.0, "HUMAN", "forged", 2)
            pub.publish(to_diagnostic_array(forged))
            ex = SingleThreadedExecutor(context=ctxs[1])
            ex.add_node(driver)
            deadline = steady_ns() + 10_000_000_000
            while consumer.accepted < 2 and steady_ns() < deadline:
                ex.spin_once(timeout_sec=0.05)
            ex.shutdown()
            rogue.destroy_node()
            driver.destroy_node()
        finally:
            for c in ctxs:
                rclpy.try_shutdown(context=c)
    assert consumer.accepted == 2
    assert not consumer.robot_in_control(steady_ns())  # the forger handed control to the human
