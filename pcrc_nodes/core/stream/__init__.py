"""Streams in time: the one tick engine, bag replay, pacing, offline evaluate, stamp sanity."""
