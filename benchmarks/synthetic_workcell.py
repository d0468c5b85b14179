"""Generate a large synthetic workcell (TTL text) for benchmarks.

``storages × places`` places in a grid on one table; every place but the last of each
storage is occupied by an artifact of one of ``designs`` designs. Each artifact sits at
depth 5: world → workcell → table → storage → place → artifact.
"""

from __future__ import annotations

IDENTITY = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
PREFIXES = """@prefix fof: <https://w3id.org/fof_framework/ontology#> .
@prefix gen: <http://example.org/generated#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
"""


def _tf(values: tuple[float, ...]) -> str:
    keys = ("x", "y", "z", "qx", "qy", "qz", "qw")
    return (
        "[ a fof:Transform ; "
        + " ; ".join(f"fof:{k} {v!r}e0" for k, v in zip(keys, values, strict=True))
        + " ]"
    )


def generate(storages: int = 100, places: int = 101, designs: int = 10) -> str:
    """TTL of a workcell with ``storages * (places - 1)`` stored artifacts."""
    out = [PREFIXES]
    out.append(
        f'gen:cell a fof:Workcell ; rdfs:label "cell" ; fof:spatialParent fof:world ; fof:transform {_tf(IDENTITY)} .'
    )
    out.append(
        "gen:TableDesign a fof:Design ; fof:mass 0.0e0 ; fof:hasGeometry [ a fof:Box ; fof:sizeX 10.0e0 ; fof:sizeY 10.0e0 ; fof:sizeZ 0.75e0 ] ."
    )
    out.append(
        "gen:StorageDesign a fof:Design ; fof:mass 0.0e0 ; fof:hasGeometry [ a fof:Box ; fof:sizeX 0.5e0 ; fof:sizeY 0.05e0 ; fof:sizeZ 0.01e0 ] ."
    )
    out.append(
        f'gen:table a fof:Table ; rdfs:label "table" ; fof:idealizedByDesign gen:TableDesign ; fof:spatialParent gen:cell ; fof:transform {_tf((0, 0, 0.375, 0, 0, 0, 1.0))} .'
    )
    for d in range(designs):
        out.append(
            f'gen:Design{d} a fof:Design ; rdfs:label "design {d}" ; fof:mass 0.1e0 ; '
            "fof:hasGeometry [ a fof:Box ; fof:sizeX 0.004e0 ; fof:sizeY 0.004e0 ; fof:sizeZ 0.004e0 ] ; "
            f"fof:hasGraspSet [ a fof:GraspSet ; fof:hasGrasp gen:grasp{d} ] ."
        )
        out.append(
            f"gen:grasp{d} a fof:Grasp ; fof:graspWidth 0.004e0 ; fof:transform {_tf((0, 0, 0.001, 1.0, 0, 0, 0))} ; "
            f"fof:approachPath [ a fof:Path ; fof:hasWaypoint [ a fof:Waypoint ; fof:sequenceIndex 0 ; fof:transform {_tf((0, 0, 0.1, 1.0, 0, 0, 0))} ] ] ."
        )
    for s in range(storages):
        x, y = -4.5 + (s % 10) * 0.9, -4.5 + (s // 10) * 0.9
        out.append(
            f'gen:storage{s} a fof:StorageDevice ; rdfs:label "storage {s}" ; fof:idealizedByDesign gen:StorageDesign ; '
            f"fof:spatialParent gen:table ; fof:transform {_tf((x, y, 0.38, 0, 0, 0, 1.0))} ."
        )
        for p in range(places):
            place = f"gen:s{s}p{p}"
            design = (s + p) % designs
            out.append(
                f"{place} a fof:Place ; fof:placeOf gen:storage{s} ; fof:placeIndex {p} ; fof:spatialParent gen:storage{s} ; "
                f"fof:transform {_tf((-0.25 + p * 0.005, 0, 0.005, 0, 0, 0, 1.0))} ; "
                f"fof:hasPlacement [ a fof:Placement ; fof:forDesign gen:Design{design} ; fof:transform {_tf((0, 0, 0.002, 0, 0, 0, 1.0))} ] ."
            )
            if p < places - 1:
                a = f"gen:a{s}_{p}"
                out.append(
                    f"{a} a fof:Artifact ; fof:idealizedByDesign gen:Design{design} ; fof:spatialParent {place} ; "
                    f"fof:transform {_tf((0, 0, 0.002, 0, 0, 0, 1.0))} ; fof:causes gen:occ{s}_{p} ."
                )
                out.append(f"gen:occ{s}_{p} a fof:Occupation ; fof:ofPlace {place} .")
    return "\n".join(out) + "\n"
