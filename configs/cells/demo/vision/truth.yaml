# ground truth of the demo cell's calibration images (vision/synth/demo_cell.h)
base: 3
base_world: "{X 850.0,Y 320.0,Z 0.0,A 20.0,B 0.0,C 0.0}"
camera_world: "{X 850.0,Y 320.0,Z 1000.0,A 0.0,B 0.0,C 180.0}"
