<?xml version="1.0"?>
<root>
  <!--This file stores intrinsic camera parameters used
   in the vpCameraParameters Class of ViSP available
   at https://visp.inria.fr/download/ .
   It can be read with the parse method of
   the vpXmlParserCamera class.-->
  <camera>
    <!--Name of the camera-->
    <name>Camera</name>
    <!--Size of the image on which camera calibration was performed-->
    <image_width>640</image_width>
    <image_height>480</image_height>
    <!--Intrinsic camera parameters computed for each projection model-->
    <model>
      <!--Projection model type-->
      <type>perspectiveProjWithoutDistortion</type>
      <!--Pixel ratio-->
      <px>600</px>
      <py>601</py>
      <!--Principal point-->
      <u0>319</u0>
      <v0>241</v0>
    </model>
    <model>
      <!--Projection model type-->
      <type>perspectiveProjWithDistortion</type>
      <!--Pixel ratio-->
      <px>598.5</px>
      <py>599.5</py>
      <!--Principal point-->
      <u0>320.5</u0>
      <v0>239.5</v0>
      <!--Undistorted to distorted distortion parameter-->
      <kud>-0.20999999999999999</kud>
      <!--Distorted to undistorted distortion parameter-->
      <kdu>0.23999999999999999</kdu>
    </model>
  </camera>
  <camera>
    <!--Name of the camera-->
    <name>Camera</name>
    <!--Size of the image on which camera calibration was performed-->
    <image_width>320</image_width>
    <image_height>240</image_height>
    <!--Intrinsic camera parameters computed for each projection model-->
    <model>
      <!--Projection model type-->
      <type>perspectiveProjWithDistortion</type>
      <!--Pixel ratio-->
      <px>300</px>
      <py>300</py>
      <!--Principal point-->
      <u0>160</u0>
      <v0>120</v0>
      <!--Undistorted to distorted distortion parameter-->
      <kud>-0.10000000000000001</kud>
      <!--Distorted to undistorted distortion parameter-->
      <kdu>0.11</kdu>
    </model>
  </camera>
  <camera>
    <!--Name of the camera-->
    <name>Other</name>
    <!--Size of the image on which camera calibration was performed-->
    <image_width>640</image_width>
    <image_height>480</image_height>
    <!--Intrinsic camera parameters computed for each projection model-->
    <model>
      <!--Projection model type-->
      <type>perspectiveProjWithoutDistortion</type>
      <!--Pixel ratio-->
      <px>800</px>
      <py>800</py>
      <!--Principal point-->
      <u0>320</u0>
      <v0>240</v0>
    </model>
  </camera>
</root>
