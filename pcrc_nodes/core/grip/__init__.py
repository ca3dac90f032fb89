"""Grip perception (thesis ch. 3): TMMAS sensor model, hand-orientation classifiers and
grip-reaction detection (the Jexo cell it serves is :mod:`pcrc_nodes.core.jexo`). Pure: no ROS
imports."""

from __future__ import annotations
