btmc: 1
name: charging
description: >
  A mobile robot must be charged and parked at its station.  Two chargers
  can charge it: the wall socket (needs the cable plugged in) and the
  induction pad (needs the robot on the pad).  Parking on the pad moves the
  robot away from the cable, unplugging it.  With the wall socket first, the
  pad's option unplugs the cable the first option waits for; putting the
  induction pad first (an achiever reorder) removes the conflict.
conditions:
  charged: Battery charged
  parked: Parked at the station
  cable_plugged: Cable plugged in
  on_pad: Robot on the induction pad
  pad_free: Induction pad is free
goals: [charged, parked]
actions:
  charge_from_wall:
    label: Charge from Wall Socket
    pre: [cable_plugged]
    post: [charged]
    duration: 10
  charge_on_pad:
    label: Charge on Induction Pad
    pre: [on_pad]
    post: [charged]
    duration: 12
  drive_onto_pad:
    label: Drive onto Pad
    pre: [pad_free]
    post: [on_pad]
    changes: [cable_plugged]
    duration: 3
  park:
    label: Park
    pre: [charged]
    post: [parked]
    duration: 2
