"""Tests of collaborative incremental programming (learning/incremental, thesis 7.3)."""
