"""Simulated kinesthetic teaching (issue 4): a scripted, human-like teacher guides the
simulated robot through real pybullet contacts and records 50 Hz demonstrations."""

from .scene import TOOLS, Scene, Tool, make_scene
from .synthesis import SCRIPTS, Script, demonstration, synthesize
from .teacher import SOURCE, HumanMotion, Move, Teacher, minimum_jerk

__all__ = [
    "SCRIPTS",
    "SOURCE",
    "TOOLS",
    "HumanMotion",
    "Move",
    "Scene",
    "Script",
    "Teacher",
    "Tool",
    "demonstration",
    "make_scene",
    "minimum_jerk",
    "synthesize",
]
