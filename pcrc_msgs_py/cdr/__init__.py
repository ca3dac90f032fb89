"""pcrc's one CDR codec: ROS 2 messages straight to and from their serialized bytes.

- :mod:`~pcrc_msgs_py.cdr.wire`: the rules every reader applies (encapsulations, strings,
  lengths), the one error type and the one set of rejection reasons (:data:`REASONS`).
- :mod:`~pcrc_msgs_py.cdr.schemas`: the Jazzy definitions of the types pcrc reads.
- :mod:`~pcrc_msgs_py.cdr.columns`: many messages of one type at once, schema-driven and
  vectorised with numpy (a replay reads a topic at a time).
- :mod:`~pcrc_msgs_py.cdr.joint_state`, :mod:`~pcrc_msgs_py.cdr.pose`: one message at a time
  on a hop (raw subscriptions, ``publish(bytes)``), for JointState (read and write) and
  PoseStamped (read).

Pinned against rclpy's ``serialize_message`` / ``deserialize_message`` over generated messages
of every type in :data:`SCHEMAS` (``tests/msgs/cdr/``).
"""

from __future__ import annotations

from pcrc_msgs_py.cdr.schemas import SCHEMAS, Schema
from pcrc_msgs_py.cdr.wire import REASONS, MessageError

__all__ = ["REASONS", "SCHEMAS", "MessageError", "Schema"]
