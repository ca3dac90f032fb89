"""pcrc_msgs_py: the wire contract of pcrc.

The single place that names every topic, its common_interfaces type, QoS, rate, units and field
meanings (`contract`), and converts between pcrc's domain values and ROS messages (`values`,
`authority`, and per-area modules). pcrc defines no custom .msg: everything travels as a
standard type a stock ROS 2 tool can echo.
"""

from __future__ import annotations

from pcrc_msgs_py.contract import TOPICS, QosKind, Topic, qos_profile, topic

__all__ = ["TOPICS", "QosKind", "Topic", "qos_profile", "topic"]
