# Turn (thesis 4.1.3): grasp the valve's handle and open it by a quarter turn, then look
# at it from above.
task: turn_valve
label: Open the valve
comment: Turn the valve handle by +90 degrees about its axis.
workcell: ../ontology/workcells/variable_workstation.ttl
steps:
  - skill: turn
    label: Quarter turn
    params:
      mechanism: vw:valve
      angle: 1.5707963267948966
  - skill: move
    label: Back off
    params:
      target: vw:valve
      height_offset: 0.25
