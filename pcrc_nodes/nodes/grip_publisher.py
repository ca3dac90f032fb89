"""grip_publisher: the TMMAS 10 x 16 frame (``grip/frame``) and grip sum (``grip/sum``) at 50 Hz,
from a pluggable source, with a tare service (``grip/tare``, std_srvs/Trigger) persisted to a file
and shared, latched, on ``grip/tare_sum``.

Sources (parameter ``source``): ``model`` (the seeded synthetic sensor model: grasp, hold,
release, again; says so in a warning and on /diagnostics), ``file`` (an .npz of recorded frames)
or ``plugin``: your hardware reader, ``plugin:=module:Class`` with keyword arguments as a JSON
object in ``plugin_args``; any object with ``next_frame() -> (10, 16)`` raw values 0..127 fits
(see ``pcrc_nodes.core.grip.source``), or ``topic``: raw frames as a hardware driver delivers them,
``sensor_msgs/Image`` (mono8 10 x 16) on ``raw_topic``, each published on arrival with the
driver's stamp (no timer: frames stopping means nothing is published). With ``adopt_tare`` the
node adopts a tare the driver shares on ``grip/tare_sum`` (the sum, spread evenly over the
cells) instead of taring itself. Every frame is checked; bad ones are counted, not sent.
A sensor whose frames stay constant or frozen longer than ``dead_after_s`` is reported dead on
/diagnostics (ERROR) and ``grip/sum`` (``sensor_ok`` 0), and nothing is counted as grasped.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Unpack

import numpy as np
from numpy.typing import NDArray
from rclpy.node import Node
from sensor_msgs.msg import Image, JointState
from std_srvs.srv import Trigger

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.grip import (
    Tare,
    frame_to_image,
    grip_sum_to_msg,
    tare_from_values,
    tare_to_msg,
)
from pcrc_msgs_py.values import NamedValues
from pcrc_nodes.core.grip.errors import DataError, PluginError
from pcrc_nodes.core.grip.sensor import GRASP_LEVEL
from pcrc_nodes.core.grip.signal import GraspDetector, SensorWatch, sensor_health
from pcrc_nodes.core.grip.source import (
    ArraySource,
    FrameError,
    FrameSource,
    ModelSource,
    check_frame,
    load_plugin,
)
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import Health, NodeOptions, declare, run_node, subscribe

__all__ = ["GripPublisher", "GripPublisherConfig", "load_tare", "main", "save_tare"]


@dataclass(frozen=True, slots=True)
class GripPublisherConfig:
    """The node's parameters, read once."""

    source: str
    seed: int
    file: str
    loop: bool
    scale: float
    plugin: str
    plugin_args: str
    rate_hz: float
    tare_file: str
    tare_frames: int
    auto_tare: bool
    dead_after_s: float
    frame_id: str
    raw_topic: str = ""
    adopt_tare: bool = False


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

    def __init__(self, source: FrameSource | None = None, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("grip_publisher", **kwargs)
        self.config = GripPublisherConfig(
            source=declare(self, "source", "model", "frame source: model | file | plugin"),
            seed=declare(self, "seed", 0, "sensor-model seed", low=0, high=2**31 - 1),
            file=declare(self, "file", "", ".npz with frames (n, 10, 16) when source = file"),
            loop=declare(self, "loop", True, "replay the file from the start when it ends"),
            scale=declare(
                self,
                "scale",
                0.0,
                "file values x scale = raw P (0: the file holds raw P)",
                low=0.0,
                high=1e6,
            ),
            plugin=declare(
                self, "plugin", "", "module:Class of your FrameSource (source = plugin)"
            ),
            plugin_args=declare(self, "plugin_args", "", "JSON object: the plugin's keyword args"),
            rate_hz=declare(
                self, "rate_hz", 50.0, "frame rate (TMMAS: 50 Hz)", low=1.0, high=1000.0
            ),
            tare_file=declare(
                self, "tare_file", "", "where the tare is kept (empty: not persisted)"
            ),
            tare_frames=declare(
                self, "tare_frames", 25, "frames averaged by a tare", low=1, high=1000
            ),
            auto_tare=declare(
                self,
                "auto_tare",
                True,
                "without a tare, tare once on the first tare_frames frames if none has a cell > 25",
            ),
            dead_after_s=declare(
                self,
                "dead_after_s",
                0.5,
                "constant/frozen frames this long = dead sensor (s)",
                low=0.02,
                high=60.0,
            ),
            frame_id=declare(self, "frame_id", "handlebar", "header.frame_id of the frames"),
            raw_topic=declare(
                self, "raw_topic", "", "source = topic: the driver's raw frames (Image mono8)"
            ),
            adopt_tare=declare(
                self,
                "adopt_tare",
                False,
                "adopt the tare a driver shares on grip/tare_sum instead of taring here",
            ),
        )
        c = self.config
        self.health = Health(self)
        self.synthetic = False
        try:
            if source is not None:
                self.source: FrameSource = source
            elif c.source == "model":
                self.source = ModelSource(c.seed)
                self.synthetic = True
            elif c.source == "file":
                self.source = ArraySource(c.file, c.loop, c.scale or None)
            elif c.source == "plugin":
                self.source = load_plugin(c.plugin, c.plugin_args)
            elif c.source == "topic":
                if not c.raw_topic:
                    raise ConfigError("parameter raw_topic: empty, needed with source = topic")
            else:
                raise ConfigError(
                    f"parameter source = {c.source!r}: expected 'model', 'file', 'plugin' or"
                    " 'topic'"
                )
        except (DataError, PluginError) as e:
            raise ConfigError(str(e)) from None
        if self.synthetic:
            self.get_logger().warning(
                "source = model: publishing SYNTHETIC frames from the TMMAS sensor model (seed"
                f" {c.seed}); set source:=file or source:=plugin for a real sensor"
            )
        self.health.state["source"] = (
            f"plugin {c.plugin}" if c.source == "plugin" and source is None else c.source
        )
        self.health.state["synthetic_source"] = str(self.synthetic).lower()
        self.tare = load_tare(c.tare_file) if c.tare_file else None
        self.tare_sum = float(self.tare.sum()) if self.tare is not None else 0.0
        self.tare_how = "file" if self.tare is not None else "none"
        self.recent: deque[NDArray[np.uint8]] = deque(maxlen=c.tare_frames)
        self.grasp = GraspDetector()
        self.watch = SensorWatch(c.dead_after_s)
        self.sensor_alive = True
        ts = topic("grip/sum")
        # frames report their matched readers on /diagnostics: a recorder knows when it hears them
        self.pub_frame = self.health.publisher(Image, "grip/frame")
        self.pub_sum = self.create_publisher(JointState, ts.name, qos_profile(ts.qos))
        self.pub_tare = self.health.publisher(JointState, "grip/tare_sum")
        self.create_service(Trigger, "grip/tare", self._on_tare)
        if c.source == "topic" and source is None:
            # the driver's frames: the contract's raw-frame decoder and stamp checks (a stamp
            # not after the last one is counted as source.stamp_not_increasing), on its topic
            subscribe(
                self, "jexo/grip/raw", self._on_raw, self.health, what="source", name=c.raw_topic
            )
        else:
            self.create_timer(1.0 / c.rate_hz, self._tick)
        if c.adopt_tare:
            subscribe(self, "grip/tare_sum", self._on_driver_tare, self.health, what="driver_tare")
        if self.tare is not None:
            self._share_tare(c.tare_frames)
        self._update_health()

    def _update_health(self) -> None:
        h = self.health
        h.state["tared"] = self.tare_how
        level, h.state["sensor"] = sensor_health(
            self.watch.state, self.synthetic or self.tare is None
        )
        h.level = bytes([level])

    def _share_tare(self, frames: int) -> None:
        stamp = max(1, self.get_clock().now().nanoseconds)
        self.pub_tare.publish(tare_to_msg(Tare(stamp, self.tare_sum, frames, self.tare_how)))

    def _on_driver_tare(self, _stamp: int, values: NamedValues, _now: int) -> None:
        tare = tare_from_values(values)  # a MessageError is counted as driver_tare.<reason>
        self.tare = np.full((10, 16), tare.tare_sum / 160.0)
        self.tare_sum, self.tare_how = float(tare.tare_sum), "adopted"
        self._update_health()

    def _on_raw(self, stamp: int, raw_frame: NDArray[np.uint8], _now: int) -> None:
        try:
            frame = check_frame(raw_frame)
        except FrameError as e:
            self.health.reject("source", e.reason, e.detail)
            return
        self._process(frame, stamp)

    def _tick(self) -> None:
        try:
            raw_frame = self.source.next_frame()
        except Exception as e:  # a lab's reader: count and report whatever it raised
            self.health.reject("source", "read_error", f"{type(e).__name__}: {e}")
            return
        try:
            frame = check_frame(raw_frame)
        except FrameError as e:
            self.health.reject("source", e.reason, e.detail)
            return
        stamp = self.get_clock().now().nanoseconds
        if stamp <= 0:  # sim time before the first /clock
            return
        self._process(frame, stamp)

    def _process(self, frame: NDArray[np.uint8], stamp: int) -> None:
        state = self.watch.update(stamp * 1e-9, frame)
        if state.alive != self.sensor_alive:
            self.sensor_alive = state.alive
            if not state.alive:
                self.grasp.reset()
                self.get_logger().error(
                    f"TMMAS looks dead: {state.reason} frames for {state.for_s:.2f} s"
                    " (unplugged, shorted or a stuck reader); nothing counts as grasped"
                )
            else:
                self.get_logger().info("TMMAS frames are live again")
            self._update_health()
            self.health.publish()
        raw = float(frame.sum())
        if state.reason == "constant":  # no hand makes every cell equal: never a grasp
            self.grasp.reset()
        # without a tare the grasp cannot be told: never reported as grasped
        grasped = (
            self.sensor_alive
            and self.tare is not None
            and state.reason != "constant"
            and self.grasp.update(frame, self.tare_sum)
        )
        if self.sensor_alive and not grasped:
            self.recent.append(frame)
            if not self.config.adopt_tare:
                self._maybe_auto_tare()
        cells = int((frame > GRASP_LEVEL).sum())
        self.pub_frame.publish(frame_to_image(stamp, frame, self.config.frame_id))
        self.pub_sum.publish(
            grip_sum_to_msg(
                stamp, raw - self.tare_sum, raw, cells, grasped, sensor_ok=self.sensor_alive
            )
        )
        self.health.accept("frame")

    def _maybe_auto_tare(self) -> None:
        c = self.config
        if self.tare is not None or not c.auto_tare or len(self.recent) < c.tare_frames:
            return
        stack = np.stack(self.recent)
        if int((stack > GRASP_LEVEL).sum()) > 0:
            self.recent.clear()  # someone touches the bar: wait for clearly unloaded frames
            return
        self.tare = np.mean(stack, axis=0)
        self.tare_sum, self.tare_how = float(self.tare.sum()), "auto"
        self.get_logger().warning(
            f"auto-tared on the first {len(stack)} unloaded frames: unloaded sum"
            f" {self.tare_sum:.1f}; call the grip/tare service to tare explicitly"
        )
        self._share_tare(len(stack))
        self._update_health()

    def _on_tare(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """Tare on the last frames; refused while the bar is grasped or before any frame."""
        if self.grasp.grasped or not self.recent or not self.sensor_alive:
            response.success = False
            response.message = (
                "sensor is dead"
                if not self.sensor_alive
                else "bar is grasped"
                if self.recent
                else "no frames yet"
            )
            return response
        tare = np.mean(np.stack(self.recent), axis=0)
        self.tare, self.tare_sum, self.tare_how = tare, float(tare.sum()), "service"
        if self.config.tare_file:
            save_tare(self.config.tare_file, tare)
        self._share_tare(len(self.recent))
        self._update_health()
        response.success = True
        response.message = f"tared on {len(self.recent)} frames: unloaded sum {self.tare_sum:.1f}"
        return response


def main(args: list[str] | None = None) -> int:
    """Run the grip publisher (``python -m pcrc_nodes.nodes.grip_publisher``)."""
    return run_node(GripPublisher, args)


if __name__ == "__main__":
    raise SystemExit(main())
