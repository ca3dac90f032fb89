"""orientation_node: hand orientation around the handlebar from ``grip/frame`` (thesis 3.2).

Detects grasp on / off (tared sum and cells above 25) and, while grasped, publishes on
``grip/orientation`` the mark 1..17, the angle around the bar and every mark's probability.
With ``fuse`` the per-frame probabilities are fused over the grasp by the recursive update
(3.1) (a Bayes model's own sensor model; an SVM's soft votes as the likelihood).

The tare follows ``grip/tare_sum`` live (latched, from the grip publisher), else ``tare_file`` or
``tare_sum``; with none of them no frame is classified (the grasp cannot be told). An empty
``model`` trains a SYNTHETIC model on generated data: logged as a warning and flagged
``synthetic_model`` on /diagnostics. Constant or frozen frames (a dead sensor) are never
counted as grasped.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Unpack

import numpy as np
from numpy.typing import NDArray
from rclpy.node import Node
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.grip import Orientation, orientation_to_msg, tare_from_values
from pcrc_msgs_py.values import NamedValues
from pcrc_nodes.core.grip.classify import OrientationBayes, OrientationSVM
from pcrc_nodes.core.grip.dataset import make_study, sample_per_position
from pcrc_nodes.core.grip.errors import ModelError
from pcrc_nodes.core.grip.persist import load_model
from pcrc_nodes.core.grip.sensor import N_POSITIONS, position_to_deg
from pcrc_nodes.core.grip.signal import GraspDetector, SensorWatch, sensor_health
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    declare,
    declare_future_tolerance,
    run_node,
    subscribe,
)
from pcrc_nodes.nodes.grip_publisher import load_tare

__all__ = ["OrientationConfig", "OrientationNode", "main"]

Model = OrientationSVM | OrientationBayes


@dataclass(frozen=True, slots=True)
class OrientationConfig:
    """The node's parameters, read once."""

    model: str
    fuse: bool
    floor: float
    tare_file: str
    tare_sum: float
    rate_hz: float
    train_subjects: int
    seed: int
    dead_after_s: float


def default_model(subjects: int, seed: int) -> OrientationSVM:
    """SVM + PCA on generated LF data of ``subjects`` subjects (40 frames a mark each)."""
    study = make_study(subjects, seed, frames=60)
    rng = np.random.default_rng(seed)
    train = sample_per_position(study.lf_of(range(1, subjects + 1)), 40 * subjects, rng)
    return OrientationSVM(pca=True).fit(train.X.astype(np.float64), train.y)


class OrientationNode(Node):
    """grip/frame -> grip/orientation while grasped."""

    def __init__(self, model: Model | None = None, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("orientation_node", **kwargs)
        self.config = c = OrientationConfig(
            model=declare(
                self, "model", "", "model file from `pcrc orientation train` (empty: train one)"
            ),
            fuse=declare(
                self, "fuse", True, "fuse frames over a grasp by the recursive update (3.1)"
            ),
            floor=declare(
                self,
                "floor",
                1e-3,
                "lowest probability a mark keeps when fusing",
                low=0.0,
                high=0.05,
            ),
            tare_file=declare(
                self, "tare_file", "", "tare written by grip_publisher (overrides tare_sum)"
            ),
            tare_sum=declare(
                self,
                "tare_sum",
                -1.0,
                "unloaded sum of the bar when there is no tare topic or file (-1: none)",
                low=-1.0,
                high=20320.0,
            ),
            rate_hz=declare(self, "rate_hz", 50.0, "processing rate", low=1.0, high=1000.0),
            train_subjects=declare(
                self, "train_subjects", 10, "subjects for the default model", low=1, high=50
            ),
            seed=declare(
                self, "seed", 0, "seed of the default model's data", low=0, high=2**31 - 1
            ),
            dead_after_s=declare(
                self,
                "dead_after_s",
                0.5,
                "constant/frozen frames this long = dead sensor (s)",
                low=0.02,
                high=60.0,
            ),
        )
        self.health = Health(self)
        self.synthetic = False
        if model is not None:
            self.model: Model = model
        elif c.model:
            try:
                self.model, meta = load_model(c.model)
            except ModelError as e:
                raise ConfigError(str(e)) from None
            if meta.get("synthetic", False):
                self.get_logger().warning(
                    f"model {c.model} was trained on SYNTHETIC data ({meta.get('source')})"
                )
                self.synthetic = True
        else:
            self.get_logger().warning(
                "no model parameter: training a SYNTHETIC model on generated data of"
                f" {c.train_subjects} simulated subjects; its marks mean nothing for a real hand"
                " (train yours with `pcrc orientation train --data`)"
            )
            self.model = default_model(c.train_subjects, c.seed)
            self.synthetic = True
        if list(self.model.classes_) != list(range(1, N_POSITIONS + 1)):
            raise ConfigError(f"model {c.model!r} does not classify the 17 marks")
        tare = load_tare(c.tare_file) if c.tare_file else None
        self.tare_sum: float | None = None
        self.tare_how = "none"
        if tare is not None:
            self.tare_sum, self.tare_how = float(tare.sum()), f"file {c.tare_file}"
        elif c.tare_sum >= 0:
            self.tare_sum, self.tare_how = c.tare_sum, "parameter"
        else:
            self.get_logger().warning(
                "no tare yet: waiting for grip/tare_sum (or set tare_file / tare_sum);"
                " frames are not classified until then"
            )
        self.grasp = GraspDetector()
        self.watch = SensorWatch(c.dead_after_s)
        self.phi: NDArray[np.float64] | None = None
        self.inbox: deque[tuple[int, NDArray[np.uint8]]] = deque(maxlen=500)
        self.last_stamp = 0
        to = topic("grip/orientation")
        self.pub = self.create_publisher(JointState, to.name, qos_profile(to.qos))
        tolerance = declare_future_tolerance(self)
        self._on_frame = subscribe(
            self, "grip/frame", self._frame, self.health, what="frame", future_tolerance=tolerance
        ).callback
        self._on_tare = subscribe(
            self, "grip/tare_sum", self._tare, self.health, what="tare", future_tolerance=tolerance
        ).callback
        self.create_timer(1.0 / c.rate_hz, self._tick)
        self._update_health()

    def _update_health(self) -> None:
        h = self.health
        h.state["synthetic_model"] = str(self.synthetic).lower()
        h.state["tare"] = (
            "none" if self.tare_sum is None else f"{self.tare_sum:.1f} ({self.tare_how})"
        )
        level, h.state["sensor"] = sensor_health(
            self.watch.state, self.synthetic or self.tare_sum is None
        )
        h.level = bytes([level])

    def _tare(self, stamp_ns: int, v: NamedValues, now_ns: int) -> None:
        t = tare_from_values(v)  # a MessageError is counted by subscribe()
        self.health.accept("tare")
        self.tare_sum, self.tare_how = t.tare_sum, f"topic, {t.source}"
        self.get_logger().info(f"tare from grip/tare_sum: {t.tare_sum:.1f} ({t.source})")
        self._update_health()

    def _frame(self, stamp: int, frame: NDArray[np.uint8], now_ns: int) -> None:
        # decoded, stamp-checked (increasing, not ahead of the clock) by subscribe()
        self.last_stamp = stamp
        self.health.accept("frame")
        self.inbox.append((stamp, frame))

    def _tick(self) -> None:
        while self.inbox:
            stamp, frame = self.inbox.popleft()
            was_alive = self.watch.state.alive
            state = self.watch.update(stamp * 1e-9, frame)
            alive = state.alive
            if alive != was_alive:
                self._update_health()
                if not alive:
                    self.get_logger().error(
                        "TMMAS looks dead (constant or frozen frames): nothing counts as grasped"
                    )
            if not alive or state.reason == "constant" or self.tare_sum is None:
                self.grasp.reset()
                self.phi = None
                self.health.state["grasped"] = "false"
                continue
            if not self.grasp.update(frame, self.tare_sum):
                self.phi = None
                self.health.state["grasped"] = "false"
                continue
            self.health.state["grasped"] = "true"
            self.pub.publish(orientation_to_msg(self._classify(stamp, frame)))

    def _classify(self, stamp: int, frame: NDArray[np.uint8]) -> Orientation:
        x = frame.reshape(-1).astype(np.float64)
        c = self.config
        if isinstance(self.model, OrientationBayes):
            if c.fuse:
                phi = self.model.prior() if self.phi is None else self.phi
                self.phi = p = self.model.update(phi, x)
            else:
                p = self.model.predict_proba(x[None, :])[0]
        else:
            p = self.model.predict_proba(x[None, :])[0]
            if c.fuse:
                prior = np.full(p.size, 1.0 / p.size) if self.phi is None else self.phi
                post = prior * p
                post = np.maximum(post / post.sum(), c.floor)
                self.phi = p = post / post.sum()
        k = int(np.argmax(p))
        # Angle: the circular mean of the marks around the winner, weighted by probability.
        idx = (np.arange(-2, 3) + k) % N_POSITIONS
        ang = 2 * np.pi * idx / N_POSITIONS
        mean = float(np.arctan2((p[idx] * np.sin(ang)).sum(), (p[idx] * np.cos(ang)).sum()))
        u = (mean * N_POSITIONS / (2 * np.pi)) % N_POSITIONS
        return Orientation(stamp, k + 1, position_to_deg(u), tuple(float(v) for v in p))


def main(args: list[str] | None = None) -> int:
    """Run the orientation node (``python -m pcrc_nodes.nodes.orientation_node``)."""
    return run_node(OrientationNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
