"""grip_publisher: the TMMAS 10 x 16 frame (``grip/frame``) and grip sum (``grip/sum``) at 50 Hz,
from a pluggable source, with a tare service (``grip/tare``, std_srvs/Trigger) persisted to a file.

Sources: ``model`` (the seeded sensor model: grasp, hold, release, again), ``file`` (an .npz of
recorded frames), or your hardware: pass any object with ``next_frame() -> (10, 16) uint8`` as
``GripPublisher(source=...)`` (see ``pcrc_nodes.core.grip.source``).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from rclpy.node import Node
from sensor_msgs.msg import Image, JointState
from std_srvs.srv import Trigger

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.grip import frame_to_image, grip_sum_to_msg
from pcrc_nodes.core.grip.sensor import GRASP_LEVEL
from pcrc_nodes.core.grip.signal import GraspDetector
from pcrc_nodes.core.grip.source import ArraySource, FrameSource, ModelSource
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import Health, declare, run_node

__all__ = ["GripPublisher", "GripPublisherConfig", "load_tare", "main", "save_tare"]


@dataclass(frozen=True, slots=True)
class GripPublisherConfig:
    """The node's parameters, read once."""

    source: str
    seed: int
    file: str
    loop: bool
    rate_hz: float
    tare_file: str
    tare_frames: int
    frame_id: str


def load_tare(path: str | Path) -> NDArray[np.float64] | None:
    """The persisted tare frame (10 x 16), or None when there is no file yet."""
    p = Path(path)
    if not p.is_file():
        return None
    a = np.loadtxt(p, ndmin=2)
    if a.shape != (10, 16):
        raise ConfigError(f"{p}: tare must be 10 rows of 16 values, got {a.shape}")
    return np.asarray(a, dtype=np.float64)


def save_tare(path: str | Path, tare: NDArray[np.float64]) -> None:
    """Write the tare frame as 10 lines of 16 numbers."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(
        p, tare, fmt="%.3f", header="pcrc TMMAS tare: mean unloaded frame, rows along the bar"
    )


class GripPublisher(Node):
    """source -> grip/frame + grip/sum; grip/tare."""

    def __init__(self, source: FrameSource | None = None, **kwargs: object) -> None:
        super().__init__("grip_publisher", **kwargs)  # type: ignore[arg-type]
        self.config = GripPublisherConfig(
            source=declare(self, "source", "model", "frame source: model | file"),
            seed=declare(self, "seed", 0, "sensor-model seed", low=0, high=2**31 - 1),
            file=declare(self, "file", "", ".npz with frames (n, 10, 16) when source = file"),
            loop=declare(self, "loop", True, "replay the file from the start when it ends"),
            rate_hz=declare(
                self, "rate_hz", 50.0, "frame rate (TMMAS: 50 Hz)", low=1.0, high=1000.0
            ),
            tare_file=declare(
                self, "tare_file", "", "where the tare is kept (empty: not persisted)"
            ),
            tare_frames=declare(
                self, "tare_frames", 25, "frames averaged by a tare", low=1, high=1000
            ),
            frame_id=declare(self, "frame_id", "handlebar", "header.frame_id of the frames"),
        )
        c = self.config
        if source is not None:
            self.source: FrameSource = source
        elif c.source == "model":
            self.source = ModelSource(c.seed)
        elif c.source == "file":
            self.source = ArraySource(c.file, c.loop)
        else:
            raise ConfigError(f"parameter source = {c.source!r}: expected 'model' or 'file'")
        self.tare = load_tare(c.tare_file) if c.tare_file else None
        self.tare_sum = float(self.tare.sum()) if self.tare is not None else 0.0
        self.recent: deque[NDArray[np.uint8]] = deque(maxlen=c.tare_frames)
        self.grasp = GraspDetector()
        self.health = Health(self)
        tf, ts = topic("grip/frame"), topic("grip/sum")
        self.pub_frame = self.create_publisher(Image, tf.name, qos_profile(tf.qos))
        self.pub_sum = self.create_publisher(JointState, ts.name, qos_profile(ts.qos))
        self.create_service(Trigger, "grip/tare", self._on_tare)
        self.create_timer(1.0 / c.rate_hz, self._tick)
        self.health.state["tared"] = str(self.tare is not None).lower()

    def _tick(self) -> None:
        frame = np.asarray(self.source.next_frame(), dtype=np.uint8)
        if frame.shape != (10, 16):
            self.health.reject("source", "bad_shape", str(frame.shape))
            return
        stamp = self.get_clock().now().nanoseconds
        if stamp <= 0:  # sim time before the first /clock
            return
        self.recent.append(frame)
        raw = float(frame.sum())
        grasped = self.grasp.update(frame, self.tare_sum)
        cells = int((frame > GRASP_LEVEL).sum())
        self.pub_frame.publish(frame_to_image(stamp, frame, self.config.frame_id))
        self.pub_sum.publish(grip_sum_to_msg(stamp, raw - self.tare_sum, raw, cells, grasped))
        self.health.accept("frame")

    def _on_tare(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """Tare on the last frames; refused while the bar is grasped or before any frame."""
        if self.grasp.grasped or not self.recent:
            response.success = False
            response.message = "bar is grasped" if self.recent else "no frames yet"
            return response
        tare = np.mean(np.stack(self.recent), axis=0)
        self.tare, self.tare_sum = tare, float(tare.sum())
        if self.config.tare_file:
            save_tare(self.config.tare_file, tare)
        self.health.state["tared"] = "true"
        response.success = True
        response.message = f"tared on {len(self.recent)} frames: unloaded sum {self.tare_sum:.1f}"
        return response


def main(args: list[str] | None = None) -> int:
    """Run the grip publisher (``python -m pcrc_nodes.nodes.grip_publisher``)."""
    return run_node(GripPublisher, args)


if __name__ == "__main__":
    raise SystemExit(main())
