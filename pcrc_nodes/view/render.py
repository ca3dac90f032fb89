"""A headless picture of what the shipped layout shows, drawn with matplotlib from a bag.

Foxglove itself cannot run on this machine (no display, no browser), so the README's screenshot
is this render of the same data: the layout's plots (C and C̄, every φ, Ω and its terms), the
authority as a state-transition band, the diagnostics' levels, and the 3-D scene at one instant,
computed by the bridge's own code (Pinocchio frames of the joint state, the wall, the expected
path and the blasting point). ``python -m pcrc_nodes.view.render BAG -o PNG [--at T]``.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from pcrc_nodes.core.observe.blasting import blasting_point, matrix_from_quat_xyzw
from pcrc_nodes.view.frames import RobotFrames
from pcrc_nodes.view.scene import ARM_CHAIN, CellGeometry

__all__ = ["BagView", "read_view", "render"]


class BagView(NamedTuple):
    """What the layout's panels read from a bag, as arrays over header stamps (s)."""

    confidence: tuple[np.ndarray, list[str], np.ndarray]
    control: tuple[np.ndarray, list[str], np.ndarray]
    authority: list[tuple[float, str]]
    diagnostics: dict[str, int]
    joints: list[tuple[float, list[str], list[float]]]
    nozzle: list[tuple[float, np.ndarray]]


def _t(msg: Any) -> float:
    return float(msg.header.stamp.sec) + float(msg.header.stamp.nanosec) * 1e-9


def _messages(bag: Path, topics: set[str]) -> Iterator[tuple[str, Any]]:
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _t_ns, raw in reader.messages(connections=conns):
            yield conn.topic, reader.deserialize(raw, conn.msgtype)


def read_view(bag: Path, namespace: str = "/anbot") -> BagView:
    """Read the series the layout plots, plus joint states and nozzle poses for the scene."""
    ns = namespace.rstrip("/")
    conf: list[tuple[float, list[str], list[float]]] = []
    ctrl: list[tuple[float, list[str], list[float]]] = []
    auth: list[tuple[float, str]] = []
    diag: dict[str, int] = {}
    joints: list[tuple[float, list[str], list[float]]] = []
    nozzle: list[tuple[float, np.ndarray]] = []
    topics = {
        f"{ns}/pcrc/confidence",
        f"{ns}/pcrc/control_value",
        f"{ns}/pcrc/authority",
        "/diagnostics",
        f"{ns}/joint_states",
        f"{ns}/nozzle/pose",
    }
    for topic, m in _messages(bag, topics):
        if topic.endswith("pcrc/confidence"):
            conf.append((_t(m), list(m.name), list(m.position)))
        elif topic.endswith("pcrc/control_value"):
            ctrl.append((_t(m), list(m.name), list(m.position)))
        elif topic.endswith("pcrc/authority"):
            auth.append((_t(m), m.status[0].message))
        elif topic == "/diagnostics":
            for s in m.status:
                diag[s.name] = int(s.level)
        elif topic.endswith("joint_states"):
            joints.append((_t(m), list(m.name), list(m.position)))
        else:
            p, o = m.pose.position, m.pose.orientation
            T = np.eye(4)
            T[:3, :3] = matrix_from_quat_xyzw([o.x, o.y, o.z, o.w])
            T[:3, 3] = [p.x, p.y, p.z]
            nozzle.append((_t(m), T))

    def table(
        rows: list[tuple[float, list[str], list[float]]],
    ) -> tuple[np.ndarray, list[str], np.ndarray]:
        if not rows:
            return np.zeros(0), [], np.zeros((0, 0))
        return np.array([r[0] for r in rows]), rows[0][1], np.array([r[2] for r in rows])

    return BagView(table(conf), table(ctrl), auth, diag, joints, nozzle)


def _nearest(rows: list[Any], t: float) -> Any:
    return min(rows, key=lambda r: abs(r[0] - t))


def render(view: BagView, out: Path, at: float | None = None, title: str = "") -> Path:
    """Draw the layout's panels from ``view`` into ``out`` (PNG); the scene at time ``at``."""
    geometry = CellGeometry.anbot()
    fig = plt.figure(figsize=(15, 8.5), dpi=100)
    grid = fig.add_gridspec(3, 2, width_ratios=(1.25, 1), hspace=0.45, wspace=0.15)
    tc, cnames, cvals = view.confidence
    tv, vnames, vvals = view.control
    ax_c = fig.add_subplot(grid[0, 0])
    ax_c.plot(tc, cvals[:, 0], label="C")
    ax_c.plot(tv, vvals[:, vnames.index("C_bar")], label="C̄")
    ax_c.set(title="confidence C, mean C̄ (5.3)", ylim=(-0.02, 1.05))
    ax_c.legend(loc="lower left")
    ax_p = fig.add_subplot(grid[1, 0], sharex=ax_c)
    for i, n in enumerate(cnames[1:], start=1):
        ax_p.plot(tc, cvals[:, i], label=f"φ {n.removeprefix('phi.')}")
    ax_p.set(title="fluid levels φ (4.3)", ylim=(-0.02, 1.05))
    ax_p.legend(loc="lower left")
    ax_o = fig.add_subplot(grid[2, 0], sharex=ax_c)
    for n, lbl in (("Omega", "Ω"), ("omega1", "ω1"), ("omega2", "ω2"), ("omega3", "ω3")):
        ax_o.plot(tv, vvals[:, vnames.index(n)], label=lbl, lw=2.0 if n == "Omega" else 1.0)
    ax_o.axhline(0.0, color="k", lw=0.6)
    ax_o.set(title="control value Ω (5.2): ≥ 0 human, < 0 robot", xlabel="t (s, header stamp)")
    ax_o.legend(loc="lower left", ncol=4)

    # authority as a state-transition band
    ax_a = fig.add_subplot(grid[2, 1], sharex=ax_c)
    if view.authority:
        ts = [a[0] for a in view.authority] + [view.authority[-1][0]]
        for (t0, state), t1 in zip(view.authority, ts[1:], strict=True):
            ax_a.broken_barh(
                [(t0, max(t1 - t0, 1e-3))],
                (0, 1),
                color="#4e98e2" if state == "HUMAN" else "#f5774d",
            )
    ax_a.set(
        title="authority (blue HUMAN, orange ROBOT) and diagnostics", yticks=[], xlabel="t (s)"
    )
    levels = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
    text = "\n".join(f"{levels.get(v, v):5} {k}" for k, v in sorted(view.diagnostics.items())[:8])
    ax_a.text(1.01, 1.0, text, transform=ax_a.transAxes, va="top", fontsize=7, family="monospace")

    # the 3-D scene at one instant
    ax3 = fig.add_subplot(grid[0:2, 1], projection="3d")
    when = at if at is not None else (view.joints[len(view.joints) // 2][0] if view.joints else 0.0)
    w, h = geometry.size
    wall = geometry.wall
    corners = [wall.to_world(np.array(c)) for c in ((0, 0), (w, 0), (w, h), (0, h))]
    ax3.add_collection3d(Poly3DCollection([corners], alpha=0.35, facecolor="#d9ccb3"))
    path = geometry.path_points()
    ax3.plot(path[:, 0], path[:, 1], path[:, 2], color="#1f59f2", lw=2, label="expected path")
    if view.joints:
        _t0, names, pos = _nearest(view.joints, when)
        frames = RobotFrames(geometry.base)
        poses = frames.link_poses(frames.joint_vector(names, pos))
        pts = np.array([(geometry.base @ poses[n])[:3, 3] for n in ARM_CHAIN])
        ax3.plot(
            pts[:, 0], pts[:, 1], pts[:, 2], "-o", color="0.45", lw=5, ms=6, label="UR-10 links"
        )
    if view.nozzle:
        _t1, T = _nearest(view.nozzle, when)
        uv = blasting_point(T[:3, 3], T[:3, 2], wall)
        if uv is not None:
            bp = wall.to_world(uv)
            jet = np.array([T[:3, 3], bp])
            ax3.plot(jet[:, 0], jet[:, 1], jet[:, 2], color="#f22", lw=1.5)
            ax3.scatter(*bp, color="#f22", s=40, label="blasting point")
    ax3.set(xlim=(-0.2, 1.6), ylim=(-1.6, 0.2), zlim=(0.0, 1.8), xlabel="x", ylabel="y", zlabel="z")
    ax3.set_box_aspect((1, 1, 1))
    ax3.view_init(elev=22, azim=-120)
    ax3.set_title(f"3-D scene at t = {when:.1f} s (frames: wall → base_link → links)")
    ax3.legend(loc="upper left", fontsize=8)
    fig.suptitle(title or "pcrc view layout, rendered headless from a bag", fontsize=12)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m pcrc_nodes.view.render BAG -o PNG [--at T] [--namespace NS]``."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("bag", type=Path)
    ap.add_argument("-o", "--output", type=Path, required=True)
    ap.add_argument("--at", type=float, default=None, help="scene instant (s, header stamp)")
    ap.add_argument("--namespace", default="/anbot")
    args = ap.parse_args(argv)
    view = read_view(args.bag, args.namespace)
    title = f"{args.bag.name}: the Foxglove layout's panels, rendered with matplotlib (Foxglove cannot run here)"
    print(render(view, args.output, args.at, title))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
