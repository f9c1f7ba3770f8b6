"""Fixtures for tests and benchmarks; never imported by the library itself.

- :mod:`tactile_lfd.testing.configs`: the composed config, cached per overrides.
- :mod:`tactile_lfd.testing.synthetic`: synthetic episodes and dataset folders.
- :mod:`tactile_lfd.testing.toy_data`: toy processed episodes for the model tests.
- :mod:`tactile_lfd.testing.recordings`: real ROS bags and videos + CSV written from an episode.
"""
