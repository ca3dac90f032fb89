# Standard ROS 2 parameter file for the grip nodes (thesis ch. 3): usable with `--params-file`.
# Topics: grip/frame, grip/sum, grip/tare_sum (grip_publisher) -> grip/orientation (orientation_node),
# grip/sum + handlebar/wrench + pcrc/signals(bm) -> grip/reaction, pcrc/signals (reaction_node).
# A real sensor: copy this file and set source, plugin/file and model (docs/guides/grip-data.md).
/**/grip_publisher:
  ros__parameters:
    source: model            # model (SYNTHETIC sensor model, flagged) | file (.npz of frames) | plugin
    seed: 0
    file: ""
    loop: true
    scale: 0.0               # file values x scale = raw P; 0: the file holds raw P 0..127
    plugin: ""               # source = plugin: module:Class with next_frame() -> (10, 16), e.g. my_lab.tmmas:Reader
    plugin_args: ""          # JSON object of the plugin's keyword arguments, e.g. '{"port": "/dev/ttyACM0"}'
    rate_hz: 50.0            # TMMAS sampling rate
    tare_file: ""            # e.g. /var/lib/pcrc/tmmas_tare.txt: written by grip/tare, read at start
    tare_frames: 25          # 0.5 s of unloaded frames per tare
    auto_tare: true          # no tare yet: tare once on the first unloaded frames (logged, shared)
    dead_after_s: 0.5        # constant or frozen frames this long: sensor reported dead
    frame_id: handlebar
/**/orientation_node:
  ros__parameters:
    model: ""                # from `pcrc orientation train -o FILE.npz`; empty: a SYNTHETIC model (flagged)
    fuse: true               # recursive update (3.1) over the frames of a grasp
    floor: 0.001
    tare_file: ""
    tare_sum: -1.0           # unloaded sum when neither grip/tare_sum nor tare_file gives one (-1: none)
    rate_hz: 50.0
    train_subjects: 10
    seed: 0
    dead_after_s: 0.5
/**/reaction_node:
  ros__parameters:
    min_increase_pct: 100.0  # a large grip increase (thesis: 126.8 % smallest human-initiated)
    trigger_ratio: 1.8
    trigger_abs: 80.0
    decide_s: 1.2
    force_rise_n: 8.0        # N: handlebar-force onset
    reflex_window_s: 60.0
    lost_after_s: 0.3
    switch_signal: bm
    rate_hz: 20.0
