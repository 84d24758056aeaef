<!--
  A Franka Emika Panda-like arm in MJCF, written for swarmik's tests, kinematics only: link
  frames placed with Euler angles in degrees (a fixed-axis "XYZ" sequence), ranges in
  degrees, and the hand's two slide fingers.

  Kinematics: the published Panda modified-DH parameters (Franka Emika, "Robot and interface
  specifications"): d1 = 0.333 m, d3 = 0.316 m, a4 = 0.0825 m, a5 = -0.0825 m, d5 = 0.384 m,
  a7 = 0.088 m, flange d = 0.107 m; the hand turned -45 degrees about the flange axis; joint
  limits from the same page (rounded to 0.01 degree).

  Licence: this file is part of swarmik (MIT OR Apache-2.0). It copies no Menagerie file.
-->
<mujoco model="panda_like">
  <compiler angle="degree" eulerseq="XYZ" boundmass="0.1" boundinertia="0.001"/>
  <default>
    <default class="panda">
      <joint axis="0 0 1" range="-166 166"/>
      <default class="finger">
        <joint type="slide" axis="0 1 0" range="0 0.04"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="link0" childclass="panda">
      <body name="link1" pos="0 0 0.333">
        <joint name="joint1"/>
        <body name="link2" euler="-90 0 0">
          <joint name="joint2" range="-101 101"/>
          <body name="link3" pos="0 -0.316 0" euler="90 0 0">
            <joint name="joint3"/>
            <body name="link4" pos="0.0825 0 0" euler="90 0 0">
              <joint name="joint4" range="-176 -4"/>
              <body name="link5" pos="-0.0825 0.384 0" euler="-90 0 0">
                <joint name="joint5"/>
                <body name="link6" euler="90 0 0">
                  <joint name="joint6" range="-1 215"/>
                  <body name="link7" pos="0.088 0 0" euler="90 0 0">
                    <joint name="joint7"/>
                    <body name="hand" pos="0 0 0.107" euler="0 0 -45">
                      <site name="tcp" pos="0 0 0.1034"/>
                      <body name="left_finger" pos="0 0 0.0584">
                        <joint name="finger_joint1" class="finger"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584" quat="0 0 0 1">
                        <joint name="finger_joint2" class="finger"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
