<!--
  The bimanual pinch-grasp scene. A template: tactile_lfd/sim/scene.py fills in the dollar placeholders
  from the task, tactile and robot configs (the TacTip fragments are generated).
  World frame: table top at z = 0, left end-effector at -x, right at +x, object axis along y.
-->
<mujoco model="pinch_grasp">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="$timestep" gravity="0 0 -9.81" cone="elliptic" impratio="$impratio"
          integrator="implicitfast"/>
  <size memory="8M"/>

  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="960"/>
    <!-- the scene camera only (videos, the gym render; not the physics or the tactile
         frames): a 512 shadow map and spheres, cylinders and capsules of 16 slices and 8
         stacks look as 2048 and 28 x 16 at the videos' 320x240 (only the shadows' edges and
         the silhouettes' outermost pixels differ; at 640x480 the shadows' edges step a
         little more), and a video frame renders faster in software GL
         (benchmarks/bench_video.py) -->
    <quality shadowsize="512" numslices="16" numstacks="8"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.8 0.76" rgb2="0.74 0.72 0.68"
             width="256" height="256"/>
    <material name="desk" texture="grid" texrepeat="12 12" reflectance="0"/>
    $tactile_assets
  </asset>

  <worldbody>
    <light name="key" pos="0.1 -0.3 0.6" dir="-0.15 0.45 -1" diffuse="0.6 0.6 0.6"
           castshadow="true"/>
    <camera name="scene" pos="0.15 -0.22 0.13" xyaxes="0.8262 0.5633 0 -0.1893 0.2776 0.9419"
            fovy="40"/>
    <camera name="front" pos="0 -0.3 0.13" xyaxes="1 0 0 0 0.35 1" fovy="45"/>
    <camera name="top" pos="0 0 0.45" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <geom name="table" type="box" size="0.3 0.3 0.02" pos="0 0 -0.02" material="desk"
          friction="$table_friction 0.005 0.0001"/>

    <body name="object" pos="0 0 $object_radius">
      <freejoint name="object"/>
      <geom name="object" type="cylinder" size="$object_radius $object_half_length"
            quat="0.70710678 0.70710678 0 0" mass="$object_mass" rgba="$object_rgba"
            friction="$object_friction 0.005 0.0001" solref="$object_solref"
            solimp="$object_solimp" condim="6"/>
    </body>

    <body name="left_target" mocap="true" pos="$left_pos" quat="$left_quat"/>
    <body name="right_target" mocap="true" pos="$right_pos" quat="$right_quat"/>
    <body name="knocker" mocap="true" pos="$knocker_park">
      <geom name="knocker" type="capsule" size="$knocker_radius $knocker_half_length"
            contype="0" conaffinity="0" rgba="0.8 0.35 0.25 1"/>
    </body>
    <body name="left_ee" pos="$left_pos" quat="$left_quat" gravcomp="1">
      <freejoint name="left_ee"/>
      $left_geoms
    </body>
    <body name="right_ee" pos="$right_pos" quat="$right_quat" gravcomp="1">
      <freejoint name="right_ee"/>
      $right_geoms
    </body>
  </worldbody>

  <contact>
    <exclude body1="left_ee" body2="object"/>
    <exclude body1="right_ee" body2="object"/>
    <exclude body1="world" body2="left_ee"/>
    <exclude body1="world" body2="right_ee"/>
    <exclude body1="world" body2="object"/>
    $contact_pairs
  </contact>

  <equality>
    <weld name="left_drive" body1="left_target" body2="left_ee" relpose="0 0 0 1 0 0 0"
          solref="$weld_solref" solimp="$weld_solimp"/>
    <weld name="right_drive" body1="right_target" body2="right_ee" relpose="0 0 0 1 0 0 0"
          solref="$weld_solref" solimp="$weld_solimp"/>
  </equality>

  <sensor>
    $tactile_sensors
  </sensor>
</mujoco>
