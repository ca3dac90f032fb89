# Labels of the generated C4 study: the robot-control intervals the hidden true
# parameters (truth.yaml) give on each session (docs/guides/fit.md).
tolerance: 1.0
sessions:
  - session: sessions/op01_s01.csv
    subject: op01      # skill 1
    robot: []
  - session: sessions/op01_s02.csv
    subject: op01      # skill 1
    robot: [[14.8, 23.4], [42.5, 56.5]]
  - session: sessions/op02_s01.csv
    subject: op02      # skill 0.25
    robot: [[7.6, 16.1], [39.5, 60.05]]
  - session: sessions/op02_s02.csv
    subject: op02      # skill 0.25
    robot: [[2.6, 18.8], [23.1, 36.5], [39.6, 46.7], [50.3, 60.05]]
  - session: sessions/op03_s01.csv
    subject: op03      # skill 0.625
    robot: [[5.8, 20.4], [48.3, 60.05]]
  - session: sessions/op03_s02.csv
    subject: op03      # skill 0.625
    robot: [[23.7, 35.8], [46.9, 60.05]]
