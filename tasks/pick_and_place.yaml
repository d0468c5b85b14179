# Pick the next housing from the housing storage and place it on the first free place
# of that storage (offline skill-based programming, thesis 8.1.2), then move away.
task: pick_and_place
label: Pick and place a housing
comment: Pick the next housing (on place 1) and put it on place 3.
workcell: ../ontology/workcells/variable_workstation.ttl
steps:
  - skill: pick
    label: Take the next housing
    params:
      object: vw:HousingDesign
      storage: vw:housing_storage
  - skill: place
    label: Put it on place 3
    params:
      storage: vw:housing_storage
      place: vw:hs_place_3
  - skill: move
    label: Look at the place used (wired to the place step's output)
    params:
      target: {from_step: 1, output: placed_at}
      height_offset: 0.2
