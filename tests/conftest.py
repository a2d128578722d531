"""Test-suite settings shared by every test module."""

from hypothesis import settings

# Property-based tests draw their examples from a fixed seed and keep no example database,
# so every run of the suite tests the same inputs: a failure is reproducible, never a
# one-in-twenty event. Tests that set their own settings keep them on top of these.
settings.register_profile("deterministic", derandomize=True, database=None, deadline=None)
settings.load_profile("deterministic")
