# Stamping (thesis Sec. 5.4.2, Fig. 5.8): pick the stamp from its holder, press it into
# the ink pad, press it onto the paper, and put it back at its original location.
task: stamping
label: Stamp the paper
comment: Pick the stamp, ink it, stamp the paper, return the stamp to its holder.
workcell: ../ontology/workcells/variable_workstation.ttl
steps:
  - skill: pick
    label: Take the stamp
    params:
      object: vw:StampDesign
      storage: vw:stamp_holder
  - skill: press
    label: Ink the stamp
    params:
      target: vw:ink_pad
      force: 10.0
      hold_time: 0.5
  - skill: press
    label: Stamp the paper
    params:
      target: vw:paper
      force: 10.0
      hold_time: 0.5
  - skill: place
    label: Put the stamp back
    params:
      storage: vw:stamp_holder
