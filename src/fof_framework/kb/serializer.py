"""A Turtle serializer that writes ``xsd:double`` values without losing precision.

rdflib's Turtle serializer prints doubles with ``"%e"`` (six significant digits), so a
pose saved and loaded again moves by up to 5e-7 m and its quaternion stops being unit
within 1e-6. Here doubles are written in the shortest scientific form that round-trips
exactly (``7.071067811865476e-01``); everything else is rdflib's Turtle.
"""

from __future__ import annotations

import math

import numpy as np
from rdflib import XSD, Literal
from rdflib.plugin import register
from rdflib.plugins.serializers.turtle import TurtleSerializer
from rdflib.serializer import Serializer
from rdflib.term import Node

FORMAT = "fof-turtle"


class LosslessTurtleSerializer(TurtleSerializer):
    """Turtle with exact ``xsd:double`` literals."""

    def label(self, node: Node, position: int) -> str:
        if isinstance(node, Literal) and node.datatype == XSD.double:
            try:
                value = float(node)
            except (TypeError, ValueError):
                return super().label(node, position)
            if math.isfinite(value):
                return np.format_float_scientific(value, unique=True, trim="0", exp_digits=2)
        return super().label(node, position)


register(FORMAT, Serializer, __name__, "LosslessTurtleSerializer")


def serializer_format(fmt: str) -> str:
    """The serializer to use for an rdflib format name (lossless Turtle for Turtle)."""
    return FORMAT if fmt in ("turtle", "ttl") else fmt
