"""The symbolic recognition (thesis Algorithm 1) on whole-task files: its gripper skills
and contacts next to the ground truth's, per demonstration.

The teaching simulator's ground truth labels a grasp ``pick`` (the descent) and
``close_gripper`` (the closing on the object), the thesis — and the recognizer — one
``pick`` (docs/teaching.md, "Whole tasks"); the table shows both, so the difference can
be read off::

    fof demo synth-task --task assembly --n 4 --seed 1 --out as1.h5
    python benchmarks/symbolic_sequences.py as1.h5
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fof_framework.demo.io import read_demonstrations
from fof_framework.recognition.sequence import GRIPPER_SKILLS, symbolic_segments

CONTACT_SKILLS = ("press", "slide", "contour", "peg_in_hole", "user")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", type=Path, nargs="+", help="whole-task (sequence) files")
    args = parser.parse_args(argv)
    for path in args.files:
        for demo in read_demonstrations(path):
            found = symbolic_segments(demo.data, sample_rate=demo.sample_rate)
            recognized = [s.label for s in found if s.label in GRIPPER_SKILLS]
            truth = [s.label for s in demo.segments if s.label in GRIPPER_SKILLS]
            contacts = sum(s.label == "contact" for s in found)
            truth_contacts = sum(s.label in CONTACT_SKILLS for s in demo.segments)
            print(
                f"{demo.name}: {contacts} contact(s), ground truth "
                f"{truth_contacts} contact skill(s)"
            )
            print(f"  recognized   {' '.join(recognized)}")
            print(f"  ground truth {' '.join(truth)}")


if __name__ == "__main__":
    main()
