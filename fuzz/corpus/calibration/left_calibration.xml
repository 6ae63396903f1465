<?xml version="1.0"?>
<opencv_storage>
<nframes>13</nframes>
<image_width>640</image_width>
<image_height>480</image_height>
<board_width>9</board_width>
<board_height>6</board_height>
<square_size>2.5000000000000001e-02</square_size>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    5.3606448604579509e+02 0. 3.4236862794762447e+02 0.
    5.3600715964389406e+02 2.3553174584684294e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -2.6511846915268783e-01 -4.6595192238778151e-02
    1.8317509615709035e-03 -3.1504525664789718e-04
    2.5214293404949328e-01</data></distortion_coefficients>
<avg_reprojection_error>4.0794233727232854e-01</avg_reprojection_error>
</opencv_storage>
