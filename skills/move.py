"""move: collision-free motion of the tool centre point to a frame of the world."""

from fof_framework.skill import VELOCITY_SCALE, ParameterSpec, Skill, SkillDeclaration


class Move(Skill):
    """Move the TCP above a target frame of the knowledge base."""

    declaration = SkillDeclaration(
        name="move",
        label="Move",
        comment=(
            "Planned, collision-free motion that brings the tool centre point to the "
            "target frame, raised by a height offset along the world z axis."
        ),
        kb_class="fof:MoveSkill",
        parameters=(
            ParameterSpec(
                "target", "fof:SpatialThing", "Target", "Frame to move to (any spatial thing)."
            ),
            ParameterSpec(
                "height_offset",
                "float",
                "Height offset",
                "Offset above the target along world z, in metres.",
                required=False,
                default=0.1,
            ),
            VELOCITY_SCALE,
        ),
    )
