"""Tests of fof_framework.planning."""
