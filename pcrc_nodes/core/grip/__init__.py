"""Grip perception (thesis ch. 3): TMMAS sensor model, hand-orientation classifiers,
grip-reaction detection and the Jexo path-following simulator. Pure: no ROS imports."""

from __future__ import annotations
