"""DDS-Security: the Fast DDS in the PyPI wheels is built without it. The evidence, pinned:
the library rclpy actually loads has no security plugins; ROS 2 security in Enforce mode fails
closed (no node starts); Permissive mode silently runs unsecured; and on an open domain any
participant can publish ``pcrc/authority`` under the arbiter's name. What the wheels do offer is
Fast DDS's TLS-over-TCP transport: with peer verification only holders of a certificate from the
cell's CA are heard (authentication and encryption per participant, no per-topic permissions).
What pcrc adds itself: authority messages signed with an HMAC key from a file, which a keyed
consumer verifies (issue 14)."""

from __future__ import annotations

import ast
import json
import os
import shutil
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
from tests.helpers.processes import child

#: solo: `make test` runs these tests alone, not beside other live tests: they send at set
#: rates for set times and count what arrives. The mutual TLS test is not solo: it waits for
#: 30 messages of the certified publisher, however long they take, and counts none of the others
solo = pytest.mark.solo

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
@solo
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
@solo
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
@solo
def test_an_unauthenticated_participant_can_impersonate_the_arbiter() -> None:
    """Without DDS-Security and without an authority key, a second participant on the domain
    publishing under the arbiter's name, with a newer (plausible) epoch, is accepted by the
    consumer when nothing contradicts it: an unkeyed consumer's checks catch stale, reordered
    and implausible messages, not forgeries; a key (below) or a closed network does."""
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


# ------------------------------------------- what pcrc adds: HMAC on authority (issue 14)


@pytest.mark.dds
@solo
def test_a_signing_arbiter_defeats_the_probes_forgery_over_dds(tmp_path: Path) -> None:
    """A real arbiter signing with a key file; a rogue participant publishes the probe's
    forgery (HUMAN, epoch 2**62, the arbiter's name) and a believable unsigned one. A keyed
    consumer accepts only the arbiter's messages; an unkeyed one rejects the far-future
    epoch and keeps following the arbiter (the probe saw every later message rejected)."""
    from rclpy.parameter import Parameter

    from pcrc_nodes.launch.cell import ROOT
    from pcrc_nodes.nodes.arbiter_node import ArbiterNode

    key_file = tmp_path / "authority.key"
    key_file.write_bytes(b"cell-secret-0123456789abcdef\n")
    key_file.chmod(0o600)
    key = b"cell-secret-0123456789abcdef"
    with claim_domain() as domain:
        ctx = Context()
        rclpy.init(context=ctx, domain_id=domain)
        try:
            arbiter = ArbiterNode(
                context=ctx,
                namespace="/anbot",
                parameter_overrides=[
                    Parameter("case_study", value=str(ROOT / "config" / "anbot_role_change.yaml")),
                    Parameter("authority_key_file", value=str(key_file)),
                ],
            )
            rogue = Node("rogue", context=ctx)
            driver = Node("robot_driver", context=ctx)
            qos = qos_profile(topic("pcrc/authority").qos)
            pub = rogue.create_publisher(DiagnosticArray, "/anbot/pcrc/authority", qos)
            keyed = AuthorityConsumer(source="/anbot/role_change_arbiter", key=key)
            open_ = AuthorityConsumer(source="/anbot/role_change_arbiter")

            def on_msg(m: DiagnosticArray) -> None:
                keyed.offer(m, steady_ns())
                open_.offer(m, steady_ns())

            driver.create_subscription(DiagnosticArray, "/anbot/pcrc/authority", on_msg, qos)
            ex = SingleThreadedExecutor(context=ctx)
            for n in (arbiter, rogue, driver):
                ex.add_node(n)
            deadline = steady_ns() + 20_000_000_000
            while keyed.accepted < 3 and steady_ns() < deadline:
                ex.spin_once(timeout_sec=0.05)
            assert keyed.accepted >= 3, (keyed, open_)
            src = "/anbot/role_change_arbiter"
            pub.publish(
                to_diagnostic_array(AuthorityMsg(10, 1, src, "HUMAN", 50.0, "HUMAN", "f", 2**62))
            )
            before = keyed.accepted, open_.accepted
            end = steady_ns() + 2_000_000_000
            while steady_ns() < end:
                ex.spin_once(timeout_sec=0.05)
            ex.shutdown()
            for n in (arbiter, rogue, driver):
                n.destroy_node()
        finally:
            rclpy.try_shutdown(context=ctx)
    assert keyed.rejected == {"unsigned": 1}, keyed.rejected
    assert open_.rejected == {"future_epoch": 1}, open_.rejected
    # the arbiter repeats every 0.1 s: both went on accepting it for the 2 s after the forgery
    assert keyed.accepted - before[0] >= 10 and open_.accepted - before[1] >= 10
    assert keyed.last is not None and keyed.last.authority == "ROBOT" and keyed.last.sig
    print(
        f"forgery: keyed consumer rejected {keyed.rejected}, unkeyed {open_.rejected};"
        f" genuine accepted after it: {keyed.accepted - before[0]} / {open_.accepted - before[1]}"
    )


@pytest.mark.dds
@solo
def test_an_arbiter_authenticating_switches_obeys_only_signed_ones(tmp_path: Path) -> None:
    """authenticate_switches: unsigned (forged) switch messages, however many, are rejected and
    counted and never hand control over; the signed operator stream then does."""
    import time

    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState, Joy

    from pcrc_msgs_py.authority import from_diagnostic_array, sign_joy
    from pcrc_msgs_py.drivers import joy_msg, switch_buttons
    from pcrc_msgs_py.values import NamedValues, to_named_values
    from pcrc_nodes.launch.cell import ROOT
    from pcrc_nodes.nodes.arbiter_node import ArbiterNode

    key = b"cell-secret-0123456789abcdef"
    key_file = tmp_path / "k"
    key_file.write_bytes(key)
    key_file.chmod(0o600)
    with claim_domain() as domain:
        ctx = Context()
        rclpy.init(context=ctx, domain_id=domain)
        try:
            arbiter = ArbiterNode(
                context=ctx,
                parameter_overrides=[
                    Parameter("case_study", value=str(ROOT / "config" / "anbot_role_change.yaml")),
                    Parameter("authority_key_file", value=str(key_file)),
                    Parameter("authenticate_switches", value=True),
                ],
            )
            rig = Node("rig", context=ctx)
            conf = rig.create_publisher(
                JointState, "pcrc/confidence", qos_profile(topic("pcrc/confidence").qos)
            )
            sw = rig.create_publisher(Joy, "switches", qos_profile(topic("switches").qos))
            auth: list[str] = []
            rig.create_subscription(
                DiagnosticArray,
                "pcrc/authority",
                lambda m: auth.append(from_diagnostic_array(m).authority),
                qos_profile(topic("pcrc/authority").qos),
            )
            ex = SingleThreadedExecutor(context=ctx)
            ex.add_node(arbiter)
            ex.add_node(rig)
            stamp = [10**9]

            def feed(seconds: float, position: int, signed: bool) -> None:
                end = time.monotonic() + seconds
                next_conf = next_sw = time.monotonic()
                while time.monotonic() < end:
                    now = time.monotonic()
                    if now >= next_conf:
                        stamp[0] += 100_000_000
                        conf.publish(to_named_values(NamedValues(stamp[0], ("C",), (1.0,))))
                        next_conf += 0.1
                    if now >= next_sw:
                        stamp[0] += 1
                        m = joy_msg(stamp[0], switch_buttons([position, 1]))
                        sw.publish(sign_joy(m, key) if signed else m)
                        next_sw += 0.05
                    ex.spin_once(timeout_sec=0.005)

            feed(1.0, 0, signed=False)  # forged: released ...
            feed(2.0, 1, signed=False)  # ... then pressed: never a grant
            forged_human = "HUMAN" in auth
            rejected = dict(arbiter.health.rejected)
            feed(0.5, 0, signed=True)  # the operator: release and press, signed
            feed(1.0, 1, signed=True)
            last = auth[-1] if auth else "none"
            ex.shutdown()
            arbiter.destroy_node()
            rig.destroy_node()
        finally:
            rclpy.try_shutdown(context=ctx)
    print(f"unsigned switches: rejected {rejected}; after signed release-and-press: {last}")
    assert not forged_human
    assert rejected.get("switches.unsigned", 0) >= 40
    assert last == "HUMAN"


# ---------------------------------------------------------------- what does work: mutual TLS

_TLS_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pcrc_tls</transport_id>
        <type>TCPv4</type>
        {listen}
        <tls>
          <private_key_file>{key}</private_key_file>
          <cert_chain_file>{cert}</cert_chain_file>
          <tmp_dh_file>{dh}</tmp_dh_file>
          <verify_file>{ca}</verify_file>
          <verify_mode><verify>VERIFY_PEER</verify><verify>VERIFY_FAIL_IF_NO_PEER_CERT</verify></verify_mode>
          <options><option>DEFAULT_WORKAROUNDS</option><option>NO_SSLV2</option><option>NO_SSLV3</option><option>SINGLE_DH_USE</option></options>
        </tls>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pcrc_tls" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>pcrc_tls</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin><initialPeersList><locator><tcpv4><address>127.0.0.1</address><physical_port>{port}</physical_port></tcpv4></locator></initialPeersList></builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
"""

_TLS_SUB = r"""
import sys, time, rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String
ctx = Context(); rclpy.init(context=ctx)
n = rclpy.create_node("robot_driver", context=ctx)
got = {}
n.create_subscription(String, "chat", lambda m: got.__setitem__(m.data, got.get(m.data, 0) + 1), 10)
ex = SingleThreadedExecutor(context=ctx); ex.add_node(n)
end = time.monotonic() + 40.0
while time.monotonic() < end and got.get("certified", 0) < 30:
    ex.spin_once(timeout_sec=0.05)
print("GOT " + repr(sorted(got.items())), flush=True)
"""

_TLS_PUB = r"""
import sys, rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String
ctx = Context(); rclpy.init(context=ctx)
n = rclpy.create_node("pub_" + sys.argv[1], context=ctx)
p = n.create_publisher(String, "chat", 10)
n.create_timer(0.05, lambda: p.publish(String(data=sys.argv[1])))
ex = SingleThreadedExecutor(context=ctx); ex.add_node(n)
try:
    ex.spin()
except KeyboardInterrupt:
    pass
"""


def _openssl(*args: str) -> None:
    subprocess.run(["openssl", *args], check=True, capture_output=True, timeout=60)


def _cert(d: Path, name: str, ca: str) -> None:
    _openssl(
        "req",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        f"{d}/{name}.key",
        "-out",
        f"{d}/{name}.csr",
        "-subj",
        f"/CN={name}",
    )
    _openssl(
        "x509",
        "-req",
        "-in",
        f"{d}/{name}.csr",
        "-CA",
        f"{d}/{ca}.pem",
        "-CAkey",
        f"{d}/{ca}.key",
        "-CAcreateserial",
        "-out",
        f"{d}/{name}.pem",
        "-days",
        "2",
    )


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.dds
@pytest.mark.skipif(shutil.which("openssl") is None, reason="needs the openssl CLI for certs")
def test_mutual_tls_transport_keeps_uncertified_participants_out(tmp_path: Path) -> None:
    """Fast DDS's TLS-over-TCP transport (built into these wheels) with peer verification: a
    publisher holding a certificate of the cell's CA is heard; one with another CA's
    certificate fails the handshake, and a default (UDP/SHM) participant never matches."""
    d = tmp_path
    for ca in ("cell_ca", "rogue_ca"):
        _openssl(
            "req",
            "-x509",
            "-newkey",
            "rsa:2048",
            "-nodes",
            "-keyout",
            f"{d}/{ca}.key",
            "-out",
            f"{d}/{ca}.pem",
            "-days",
            "2",
            "-subj",
            f"/CN={ca}",
        )
    _cert(d, "driver", "cell_ca")
    _cert(d, "certified", "cell_ca")
    _cert(d, "rogue", "rogue_ca")
    _openssl("dhparam", "-out", f"{d}/dh.pem", "1024")
    port = _free_port()

    def profile(name: str, ca: str, listen: bool) -> str:
        path = d / f"{name}.xml"
        path.write_text(
            _TLS_PROFILE.format(
                listen=f"<listening_ports><port>{port}</port></listening_ports>" if listen else "",
                key=d / f"{name}.key",
                cert=d / f"{name}.pem",
                dh=d / "dh.pem",
                ca=d / f"{ca}.pem",
                port=port,
            )
        )
        return str(path)

    with claim_domain() as domain:
        base = subprocess_env(domain, dict(os.environ))
        # ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST makes the rmw add its own UDP/SHM transports
        # beside the profile's, which lets every participant in: a TLS cell must not set it
        base.pop("ROS_AUTOMATIC_DISCOVERY_RANGE")
        env = {
            n: {**base, "FASTRTPS_DEFAULT_PROFILES_FILE": profile(n, ca, n == "driver")}
            for n, ca in (("driver", "cell_ca"), ("certified", "cell_ca"), ("rogue", "rogue_ca"))
        }
        plain = {**base, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        py = [sys.executable, "-c"]
        with (
            child([*py, _TLS_SUB], env=env["driver"]) as sub,
            child([*py, _TLS_PUB, "certified"], env=env["certified"]),
            child([*py, _TLS_PUB, "rogue"], env=env["rogue"]) as rogue,
            child([*py, _TLS_PUB, "plain"], env=plain),
        ):
            assert sub.wait_for_line(r"^GOT ", 60.0, stream="stdout"), sub.err[-2000:]
    # Fast DDS may log (in colour) to the same stream: take only the GOT line itself.
    line = next(x for x in sub.out.splitlines() if x.startswith("GOT "))
    got = dict(ast.literal_eval(line[len("GOT ") :].strip()))
    print(f"mutual TLS: received {got}")
    assert got.get("certified", 0) >= 30
    assert "rogue" not in got and "plain" not in got
    assert "Handshake failed" in rogue.out + rogue.err  # refused at the TLS handshake
