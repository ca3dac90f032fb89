"""Reusable test helpers: DDS isolation (`dds`) and subprocesses that are always stopped
(`processes`)."""
