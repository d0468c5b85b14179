"""Tests of the pybullet simulation (marked ``sim``)."""
