# Standard ROS 2 parameter file for the ANBOT cells (usable with `--params-file` by any ROS 2
# tool). Wall frame: origin at the bottom-left corner of the 1.2 x 1.8 m wall section, u along
# the wall (x), v up (z); the expected (blue) path of the role-change experiments is the loop
# below, sections 1 top, 2 right, 3 bottom, 4 left.
/**/blasting:
  ros__parameters:
    wall_origin: [0.0, 0.0, 0.0]
    wall_u: [1.0, 0.0, 0.0]
    wall_v: [0.0, 0.0, 1.0]
    path_vertices: [0.2, 1.2, 1.0, 1.2, 1.0, 0.6, 0.2, 0.6, 0.2, 1.2]
    path_sections: [1, 2, 3, 4]
    min_speed: 0.02
    t_step: 0.1
/**/switches:
  ros__parameters:
    signals: [bm, bb]
    enable_buttons: [0, 2]
    panic_buttons: [1, 3]
/**/arbiter:
  ros__parameters:
    require_switch: true
    enable_button: 0       # Bm's enabling contact
    panic_button: 1        # Bm's panic contact
    confidence_budget: 0.5 # s: 5 missed 10 Hz ticks
    switch_budget: 0.25    # s: 5 missed 20 Hz switch messages
