"""Simulated kinesthetic teaching (issue 4): a scripted, human-like teacher guides the
simulated robot through real pybullet contacts and records 50 Hz demonstrations."""

from .skills import SKILLS, Scene, make_scene, synthesize
from .teacher import SOURCE, HumanMotion, Move, Teacher, minimum_jerk

__all__ = [
    "SKILLS",
    "SOURCE",
    "HumanMotion",
    "Move",
    "Scene",
    "Teacher",
    "make_scene",
    "minimum_jerk",
    "synthesize",
]
