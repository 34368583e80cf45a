%YAML:1.0
---
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1100., 0., 6.4529999999999995e+02, 0., 1100.,
       4.7860000000000002e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -1.2000000000000000e-01, 5.0000000000000003e-02,
       5.0000000000000001e-04, -2.9999999999999997e-04, 0. ]
