"""place: put the held artifact on a place using the design-place transform (thesis 8.1.4)."""

from fof_framework.skill import VELOCITY_SCALE, OutputSpec, ParameterSpec, Skill, SkillDeclaration


class Place(Skill):
    """Place the held artifact on a given place, or the first free place of a storage."""

    declaration = SkillDeclaration(
        name="place",
        label="Place",
        comment=(
            "Put the artifact held by the gripper onto a place of a storage. The pose "
            "comes from the placement transform between the artifact's design and the "
            "place; the place becomes occupied."
        ),
        kb_class="fof:PlaceSkill",
        parameters=(
            ParameterSpec("storage", "fof:StorageDevice", "Into storage", "Storage to place into."),
            ParameterSpec(
                "place",
                "fof:Place",
                "Place",
                "Place of that storage; the free place of lowest index when omitted.",
                required=False,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(OutputSpec("placed_at", "fof:Place", "Place used"),),
    )
