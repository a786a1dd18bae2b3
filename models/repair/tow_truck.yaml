btmc: 1
name: tow-truck
description: >
  A robot car must get to the dock.  It can drive there when the path is
  clear, or call a tow truck when one is available; towing clears the path as
  a side effect.  With driving first, a failed "drive" option is restarted
  by the tow truck's work elsewhere in the tree (Assumption 2) and the tick
  jumps back to a lower DFS number (progress).  Giving the tow truck priority
  (moving its action before drive_to_dock in the file) is the repair.
conditions:
  at_dock: At Dock
  path_clear: Path to Dock is clear
  tow_available: Tow Truck available
goals: [at_dock]
actions:
  drive_to_dock:
    label: Drive to Dock
    pre: [path_clear]
    post: [at_dock]
    duration: 5
  call_tow:
    label: Call Tow Truck
    pre: [tow_available]
    post: [at_dock]
    changes: [path_clear]       # the truck pushes the wreck aside on its way
    duration: 8
