# Offline skill-based programming (thesis 8.1.2): take the next housing from the
# housing storage and put it on the first free place of that storage, then move away.
task: pick_and_place_housing
label: Re-sort a housing
comment: Pick the next housing of the housing storage and place it on a free place.
workcell: ../ontology/workcells/variable_workstation.ttl
steps:
  - skill: pick
    label: Take the next housing
    params:
      object: vw:HousingDesign
      storage: vw:housing_storage
  - skill: place
    label: Put it on the last place
    params:
      storage: vw:housing_storage
      place: vw:hs_place_5
      velocity_scale: 0.3
  - skill: move
    label: Clear the workspace
    params:
      target: vw:housing_storage
      height_offset: 0.25
