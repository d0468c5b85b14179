# Touch and pick (thesis 8.2.1, Fig. 8.3): locate the next housing of the housing storage
# by touch (linear exploration along the storage's places, stop at contact, correct the
# KB's belief), pick it, and put it on the last place.
#
# The housing is a free-standing 0.15 kg box: pushed sideways it starts to slide at about
# 0.4 N, long before the 5 N contact threshold of demonstration segmentation, so the touch
# stops at 0.3 N (its default). tests/sim/test_contact_skills.py runs this task with the
# simulated world differing from the KB (a housing the KB believes on place 1 is gone).
task: touch_and_pick
label: Touch and pick a housing
comment: Find the next housing by touch, pick it and place it on place 5.
workcell: ../ontology/workcells/variable_workstation.ttl
steps:
  - skill: touch
    label: Find the next housing
    params:
      storage: vw:housing_storage
      object: vw:HousingDesign
      force_threshold: 0.3
  - skill: pick
    label: Take what the touch found
    params:
      artifact: {from_step: 0, output: touched_artifact}
  - skill: place
    label: Put it on the last place
    params:
      storage: vw:housing_storage
      place: vw:hs_place_5
