"""The robot share beside the arbiter: alpha and g for each authority decision, ROS-free.

:class:`ShareArbiter` asks the arbiter's safety gate whether it lets the model decide now (the
gate's verdict for a model that would give the human control: HUMAN exactly when no input is
stale, the switch is in its middle position and nothing is latched) and hands that, with the
newest control state, to :class:`pcrc_nodes.core.model.share.RobotShare`. The gate's check has
no effect of its own beyond the decision the arbiter just made at the same time (latching and
un-latching depend on the inputs, not on the model), so asking it twice changes nothing.
"""

from __future__ import annotations

from pcrc_nodes.core.chain.arbiter import ArbiterCore, Decision
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.model.share import RobotShare, ShareParams, ShareValue

__all__ = ["ShareArbiter"]


class ShareArbiter:
    """alpha and g to publish with each of an :class:`ArbiterCore`'s decisions."""

    def __init__(self, core: ArbiterCore, params: ShareParams) -> None:
        self.core = core
        self.share = RobotShare(params)

    def gate_open(self, now_ns: int) -> bool:
        """Whether the safety gate lets the model decide at ``now_ns``."""
        return self.core.gate.decide(Authority.HUMAN, now_ns).authority is Authority.HUMAN

    def value(self, d: Decision, now_ns: int) -> ShareValue:
        """The share accompanying decision ``d`` (made at ``now_ns``). A decision for the robot
        the model did not ask for (a panic, a release) closes the gate whatever it says."""
        open_ = self.gate_open(now_ns)
        if d.authority is Authority.ROBOT and d.model is Authority.HUMAN:
            open_ = False
        return self.share.update(self.core.last_state, open_)
