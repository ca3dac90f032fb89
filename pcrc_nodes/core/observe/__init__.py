"""Observation: driver samples to model signals (kinematics, blasting geometry, extractors)."""
