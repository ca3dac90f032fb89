"""Fixtures for the tools' tests: a DDS domain and rclpy context of each test's own."""

from __future__ import annotations

from tests.helpers.dds import ros_ctx, ros_domain_id

__all__ = ["ros_ctx", "ros_domain_id"]
