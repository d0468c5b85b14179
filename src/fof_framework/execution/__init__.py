"""Execution of tasks: skills expand into primitives that run on a robot (thesis 8.1.3)."""
