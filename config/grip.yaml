# Standard ROS 2 parameter file for the grip nodes (thesis ch. 3): usable with `--params-file`.
# Topics: grip/frame, grip/sum (grip_publisher) -> grip/orientation (orientation_node),
# grip/sum + handlebar/wrench + pcrc/signals(bm) -> grip/reaction, pcrc/signals (reaction_node).
/**/grip_publisher:
  ros__parameters:
    source: model            # model (seeded TMMAS sensor model) | file (.npz of frames)
    seed: 0
    file: ""
    loop: true
    rate_hz: 50.0            # TMMAS sampling rate
    tare_file: ""            # e.g. /var/lib/pcrc/tmmas_tare.txt: written by grip/tare, read at start
    tare_frames: 25          # 0.5 s of unloaded frames per tare
    frame_id: handlebar
/**/orientation_node:
  ros__parameters:
    model: ""                # from `pcrc orientation train -o FILE`; empty trains SVM+PCA on generated data
    fuse: true               # recursive update (3.1) over the frames of a grasp
    floor: 0.001
    tare_file: ""
    tare_sum: 735.0          # unloaded sum of the bar (thesis: < 800) when there is no tare file
    rate_hz: 50.0
    train_subjects: 10
    seed: 0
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
