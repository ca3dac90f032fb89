"""A headless picture of what the shipped layout shows, drawn with matplotlib from a bag.

Foxglove itself cannot run on this machine (no display, no browser), so the README's screenshot
is this render of the same data: the layout's plots (C and C̄, every φ, Ω and its terms), the
authority as a state-transition band, the diagnostics' levels, and the 3-D scene at one instant,
computed by the bridge's own code (Pinocchio frames of the joint state, the wall, the expected
path and the blasting point). ``python -m pcrc_nodes.view.render BAG -o PNG [--at T]``; a Jexo bag (its
``jexo/laser/pose``) is drawn as the Jexo layout: C, C̄, φ and Ω where the bag has them, F_H and
F_R with F_G on a right axis, authority with the rule at each change, the Jexo's scene from its
URDF, the raw grip frame through the turbo colour map.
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

from pcrc_nodes import cell_kinds
from pcrc_nodes.bags.io.opener import list_topics, open_bag
from pcrc_nodes.core.observe.blasting import blasting_point, matrix_from_quat_xyzw
from pcrc_nodes.view.frames import RobotFrames
from pcrc_nodes.view.scene import ARM_CHAIN, CellGeometry

__all__ = [
    "BagView",
    "JexoView",
    "draw_scene",
    "read_jexo_view",
    "read_view",
    "render",
    "render_bag",
    "render_jexo",
    "render_jexo_bag",
]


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
    opened = open_bag(bag, topics.__contains__)
    for rt, _t_ns, raw in opened.messages():
        yield rt.topic, opened.deserialize(raw, rt.msgtype)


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


def draw_scene(
    ax3: Any,
    geometry: CellGeometry,
    arm: np.ndarray | None,
    beam: tuple[np.ndarray, np.ndarray] | None,
    *,
    arm_label: str,
    point_label: str = "blasting point",
) -> None:
    """The scene the bridge sends, on a matplotlib 3-D axis: the wall, every expected path,
    the arm through ``arm`` (N x 3, wall frame) and the jet or beam ``(origin, wall point)``."""
    corners = geometry.wall_corners()
    ax3.add_collection3d(Poly3DCollection([corners], alpha=0.35, facecolor="#d9ccb3"))
    for k, path in enumerate(geometry.all_path_points()):
        label = "expected path" if k == 0 else None
        ax3.plot(path[:, 0], path[:, 1], path[:, 2], color="#1f59f2", lw=2, label=label)
    if arm is not None:
        ax3.plot(arm[:, 0], arm[:, 1], arm[:, 2], "-o", color="0.45", lw=5, ms=6, label=arm_label)
    if beam is not None:
        origin, point = beam
        jet = np.array([origin, point])
        ax3.plot(jet[:, 0], jet[:, 1], jet[:, 2], color="#f22", lw=1.5)
        ax3.scatter(*point, color="#f22", s=40, label=point_label)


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
    arm = beam = None
    if view.joints:
        _t0, names, pos = _nearest(view.joints, when)
        frames = RobotFrames(geometry.base)
        poses = frames.link_poses(frames.joint_vector(names, pos))
        arm = np.array([(geometry.base @ poses[n])[:3, 3] for n in ARM_CHAIN])
    if view.nozzle:
        _t1, T = _nearest(view.nozzle, when)
        uv = blasting_point(T[:3, 3], T[:3, 2], geometry.wall)
        if uv is not None:
            beam = (T[:3, 3], geometry.wall.to_world(uv))
    draw_scene(ax3, geometry, arm, beam, arm_label="UR-10 links")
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


class JexoView(NamedTuple):
    """What the Jexo layout's panels read from a bag, over header stamps (s)."""

    namespace: str
    confidence: tuple[np.ndarray, list[str], np.ndarray]
    control: tuple[np.ndarray, list[str], np.ndarray]
    authority: list[tuple[float, str, str]]
    f_h: np.ndarray  # (n, 3): t, x, y
    f_r: np.ndarray  # (n, 3): t, x, y
    f_g: np.ndarray  # (m, 2): t, F_G (tared sum, the bridge's GripForce)
    frames: list[tuple[float, np.ndarray]]  # raw 10 x 16 grip frames
    joints: list[tuple[float, list[str], list[float]]]
    laser: list[tuple[float, np.ndarray]]  # recorded laser points (wall frame)
    diagnostics: dict[str, int]


def read_jexo_view(bag: Path, namespace: str = "/jexo") -> JexoView:
    """Read the Jexo layout's series from a bag; its namespace resolved from the bag."""
    from pcrc_nodes.view.derive import GripForce
    from pcrc_nodes.view.export import bag_namespace

    ns = bag_namespace(set(list_topics(bag)), namespace)
    rows: dict[str, list[Any]] = {}
    auth: list[tuple[float, str, str]] = []
    diag: dict[str, int] = {}
    grip = GripForce()
    fg: list[tuple[float, float]] = []
    frames: list[tuple[float, np.ndarray]] = []
    joints: list[tuple[float, list[str], list[float]]] = []
    laser: list[tuple[float, np.ndarray]] = []
    names = {
        f"{ns}/{n}": n
        for n in (
            "pcrc/confidence",
            "pcrc/control_value",
            "pcrc/authority",
            "handlebar/wrench",
            "jexo/guidance/applied",
            "grip/tare_sum",
            "grip/frame",
            "joint_states",
            "jexo/laser/pose",
        )
    }
    names["/diagnostics"] = "diagnostics"
    for topic, m in _messages(bag, set(names)):
        n = names[topic]
        if n in ("pcrc/confidence", "pcrc/control_value"):
            rows.setdefault(n, []).append((_t(m), list(m.name), list(m.position)))
        elif n == "pcrc/authority":
            st = m.status[0]
            reason = next((kv.value for kv in st.values if kv.key == "reason"), "")
            auth.append((_t(m), st.message, reason))
        elif n in ("handlebar/wrench", "jexo/guidance/applied"):
            f = m.wrench.force
            rows.setdefault(n, []).append((_t(m), f.x, f.y))
        elif n == "grip/tare_sum":
            grip.on_tare(m)
        elif n == "grip/frame":
            value = grip.on_frame(m)
            if value is not None:
                fg.append((_t(m), value["F_G"]))
            frames.append((_t(m), np.frombuffer(bytes(m.data), np.uint8).reshape(10, 16)))
        elif n == "joint_states":
            joints.append((_t(m), list(m.name), list(m.position)))
        elif n == "jexo/laser/pose":
            p = m.pose.position
            laser.append((_t(m), np.array([p.x, p.y, p.z])))
        else:
            for status in m.status:
                diag[status.name] = int(status.level)

    def table(key: str) -> tuple[np.ndarray, list[str], np.ndarray]:
        r = rows.get(key, [])
        if not r:
            return np.zeros(0), [], np.zeros((0, 0))
        return np.array([x[0] for x in r]), r[0][1], np.array([x[2] for x in r])

    def forces(key: str) -> np.ndarray:
        return np.array(rows.get(key, []), dtype=float).reshape(-1, 3)

    return JexoView(
        ns,
        table("pcrc/confidence"),
        table("pcrc/control_value"),
        auth,
        forces("handlebar/wrench"),
        forces("jexo/guidance/applied"),
        np.array(fg, dtype=float).reshape(-1, 2),
        frames,
        joints,
        laser,
        diag,
    )


def render_jexo(view: JexoView, out: Path, at: float | None = None, title: str = "") -> Path:
    """Draw the Jexo layout's panels from ``view`` into ``out`` (PNG); scene and grip frame at
    time ``at``. Without joint states in the bag, the arm is the simulator's own
    `joint_positions` of the recorded laser point at the nominal stand-off (said in the title)."""
    from pcrc_nodes.core.jexo.params import JexoParams
    from pcrc_nodes.core.jexo.pointing import JOINT_NAMES, joint_positions
    from pcrc_nodes.view.derive import CellKind, Deriver

    kind = CellKind.jexo()
    geometry = kind.geometry
    fig = plt.figure(figsize=(15, 9.5), dpi=100)
    grid = fig.add_gridspec(4, 2, width_ratios=(1.25, 1), hspace=0.55, wspace=0.15)
    ax_c = fig.add_subplot(grid[0, 0])
    tc, cnames, cvals = view.confidence
    tv, vnames, vvals = view.control
    if len(tc):
        ax_c.plot(tc, cvals[:, 0], label="C", lw=2)
        for i, n in enumerate(cnames[1:], start=1):
            ax_c.plot(tc, cvals[:, i], label=f"φ {n.removeprefix('phi.')}", lw=1)
    if len(tv):
        ax_c.plot(tv, vvals[:, vnames.index("C_bar")], label="C̄")
    if not (len(tc) or len(tv)):
        ax_c.text(
            0.5,
            0.5,
            "no pcrc/confidence in this bag (the cell runs no aggregator yet)",
            transform=ax_c.transAxes,
            ha="center",
            va="center",
            fontsize=9,
        )
    else:
        ax_c.legend(loc="lower left", ncol=4, fontsize=8)
    ax_c.set(title="confidence C, mean C̄, fluid levels φ", ylim=(-0.02, 1.05))
    ax_o = fig.add_subplot(grid[1, 0], sharex=ax_c)
    if len(tv):
        for n, lbl in (("Omega", "Ω"), ("omega1", "ω1"), ("omega2", "ω2"), ("omega3", "ω3")):
            ax_o.plot(tv, vvals[:, vnames.index(n)], label=lbl, lw=2.0 if n == "Omega" else 1.0)
        ax_o.legend(loc="lower left", ncol=4, fontsize=8)
    else:
        ax_o.text(
            0.5,
            0.5,
            "no pcrc/control_value in this bag (the cell runs no arbiter yet)",
            transform=ax_o.transAxes,
            ha="center",
            va="center",
            fontsize=9,
        )
    ax_o.axhline(0.0, color="k", lw=0.6)
    ax_o.set(title="control value Ω (5.2): ≥ 0 human, < 0 robot")
    ax_f = fig.add_subplot(grid[2, 0], sharex=ax_c)
    for arr, name, colours in (
        (view.f_h, "F_H", ("#1f1f1f", "#7f7f7f")),
        (view.f_r, "F_R", ("#9467bd", "#c5b0d5")),
    ):
        if len(arr):
            ax_f.plot(arr[:, 0], arr[:, 1], lw=0.8, color=colours[0], label=f"{name} x")
            ax_f.plot(arr[:, 0], arr[:, 2], lw=0.8, color=colours[1], label=f"{name} y")
    ax_f.set(
        title="F_H (handlebar), F_R (applied) in N; F_G (grip, tared sum) right axis", ylabel="N"
    )
    ax_g = ax_f.twinx()
    if len(view.f_g):
        ax_g.plot(view.f_g[:, 0], view.f_g[:, 1], lw=0.8, color="#2ca02c", label="F_G")
    ax_g.set_ylabel("F_G (tared sum)")
    h1, l1 = ax_f.get_legend_handles_labels()
    h2, l2 = ax_g.get_legend_handles_labels()
    ax_f.legend(h1 + h2, l1 + l2, loc="upper left", ncol=5, fontsize=7)
    ax_a = fig.add_subplot(grid[3, 0], sharex=ax_c)
    if view.authority:
        ts = [a[0] for a in view.authority] + [view.authority[-1][0]]
        prev = None
        for (t0, state, reason), t1 in zip(view.authority, ts[1:], strict=True):
            ax_a.broken_barh(
                [(t0, max(t1 - t0, 1e-3))],
                (0, 1),
                color="#4e98e2" if state == "HUMAN" else "#f5774d",
            )
            rule = reason.split(":")[0]
            if (state, rule) != prev:
                ax_a.text(t0, 1.05, rule, fontsize=6, rotation=90, va="bottom")
                prev = (state, rule)
    ax_a.set(
        title="authority (blue HUMAN, orange ROBOT; rule at each change)",
        yticks=[],
        ylim=(0, 1.6),
        xlabel="t (s, header stamp)",
    )

    when = at
    if when is None:
        series = view.joints or view.laser
        when = series[len(series) // 2][0] if series else 0.0
    arm = beam = None
    note = "frames: wall → jexo_aim → links (Pinocchio, config/urdf/jexo.urdf)"
    joints = None
    if view.joints:
        _tj, names, pos = _nearest(view.joints, when)
        joints = (names, pos)
    elif view.laser:
        _tl, p = _nearest(view.laser, when)
        q = joint_positions(p[:2], JexoParams().standoff)
        joints = (list(JOINT_NAMES), list(q))
        note = "no joint_states in this bag: arm = the sim's joint_positions at 0.5 m stand-off"
    if joints is not None:
        deriver = Deriver(kind=kind)
        js = type("JointState", (), {"name": joints[0], "position": joints[1]})()
        if deriver.frames(js) is not None and deriver.link_poses is not None:
            arm = np.array([(geometry.base @ deriver.link_poses[n])[:3, 3] for n in geometry.chain])
            beam = deriver.beam
    ax3 = fig.add_subplot(grid[0:3, 1], projection="3d")
    draw_scene(ax3, geometry, arm, beam, arm_label="Jexo links", point_label="laser point")
    if view.laser:
        _tl, p = _nearest(view.laser, when)
        ax3.scatter(*p, color="k", marker="x", s=30, label="recorded laser point")
    ax3.set(
        xlim=(-0.2, 1.2),
        ylim=(-1.0, 0.4),
        zlim=(-0.2, 1.2),
        xlabel="x",
        ylabel="y (up)",
        zlabel="z (to the operator)",
    )
    ax3.set_box_aspect((1, 1, 1))
    ax3.view_init(elev=20, azim=-60, vertical_axis="y")
    ax3.set_title(f"3-D scene at t = {when:.1f} s\n{note}", fontsize=9)
    ax3.legend(loc="upper left", fontsize=7)
    sub = grid[3, 1].subgridspec(1, 2, width_ratios=(1.7, 1.0))
    ax_i = fig.add_subplot(sub[0, 0])
    ax_d = fig.add_subplot(sub[0, 1])
    ax_d.axis("off")
    if view.frames:
        tf, frame = _nearest(view.frames, when)
        im = ax_i.imshow(frame, cmap="turbo", vmin=0, vmax=127, aspect="auto")
        fig.colorbar(im, ax=ax_i, fraction=0.04)
        ax_i.set_title(f"TMMAS grip frame (raw) at t = {tf:.2f} s, turbo 0..127", fontsize=9)
    ax_i.set(xticks=[], yticks=[])
    levels = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
    text = "\n".join(f"{levels.get(v, v):5} {k}" for k, v in sorted(view.diagnostics.items())[:8])
    ax_d.text(
        0.0,
        1.0,
        "diagnostics\n" + (text or "(no /diagnostics in this bag)"),
        transform=ax_d.transAxes,
        va="top",
        fontsize=7,
        family="monospace",
    )
    fig.suptitle(title or "pcrc view Jexo layout, rendered headless from a bag", fontsize=12)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


def render_bag(
    bag: Path, out: Path, at: float | None = None, title: str = "", namespace: str | None = None
) -> Path:
    """A role-change cell's bag drawn as its layout (`pcrc_nodes.cell_kinds.ROLE_CHANGE`)."""
    return render(read_view(bag, namespace or "/anbot"), out, at, title)


def render_jexo_bag(
    bag: Path, out: Path, at: float | None = None, title: str = "", namespace: str | None = None
) -> Path:
    """A Jexo bag drawn as the Jexo layout (`pcrc_nodes.cell_kinds.JEXO`)."""
    return render_jexo(read_jexo_view(bag, namespace or "/jexo"), out, at, title)


def main(argv: list[str] | None = None) -> int:
    """``python -m pcrc_nodes.view.render BAG -o PNG [--at T] [--namespace NS]``."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("bag", type=Path)
    ap.add_argument("-o", "--output", type=Path, required=True)
    ap.add_argument("--at", type=float, default=None, help="scene instant (s, header stamp)")
    ap.add_argument(
        "--namespace", default=None, help="default: the cell kind's (/anbot, /jexo for a Jexo bag)"
    )
    args = ap.parse_args(argv)
    title = f"{args.bag.name}: the Foxglove layout's panels, rendered with matplotlib (Foxglove cannot run here)"
    kind = cell_kinds.for_topics(list_topics(args.bag))
    print(kind.part("render")(args.bag, args.output, args.at, title, args.namespace))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
