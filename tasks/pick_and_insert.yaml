# Motor insertion (thesis Sec. 8.2.2, Fig. 8.5): pick the next motor from the motor
# storage, insert it with force into the bore of the target housing clamped in the
# fixture, then move away above the fixture.
task: pick_and_insert
label: Insert a motor into the housing
comment: Pick the next motor (on place 1) and insert it into the bore of the target housing.
workcell: ../ontology/workcells/variable_workstation.ttl
steps:
  - skill: pick
    label: Take the next motor
    params:
      object: vw:MotorDesign
      storage: vw:motor_storage
  - skill: insert
    label: Insert it into the target housing
    params:
      place: vw:fixture_insert_place
      force: 10.0
  - skill: move
    label: Move away above the fixture
    params:
      target: vw:fixture
      height_offset: 0.25
