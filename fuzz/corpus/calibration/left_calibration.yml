%YAML:1.0
---
nframes: 13
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.5000000000000001e-02
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3606448604579509e+02, 0., 3.4236862794762447e+02, 0.,
       5.3600715964389406e+02, 2.3553174584684294e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -2.6511846915268783e-01, -4.6595192238778151e-02,
       1.8317509615709035e-03, -3.1504525664789718e-04,
       2.5214293404949328e-01 ]
avg_reprojection_error: 4.0794233727232854e-01
