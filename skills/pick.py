"""pick: grasp an artifact of a design with its grasp set and lift it (thesis 8.2.1)."""

from fof_framework.skill import VELOCITY_SCALE, OutputSpec, ParameterSpec, Skill, SkillDeclaration


class Pick(Skill):
    """Pick the next artifact of a design, optionally only from one storage."""

    declaration = SkillDeclaration(
        name="pick",
        label="Pick",
        comment=(
            "Grasp the next artifact of the given design (the occupied place of lowest "
            "index in the storage) using the design's grasp set, approach and departure "
            "paths, and lift it."
        ),
        kb_class="fof:PickSkill",
        parameters=(
            ParameterSpec("object", "fof:Design", "Object", "Design (object type) to pick."),
            ParameterSpec(
                "storage",
                "fof:StorageDevice",
                "From storage",
                "Storage to take the artifact from; any storage when omitted.",
                required=False,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(OutputSpec("picked_artifact", "fof:Artifact", "Picked artifact"),),
    )
