<!--
  A UR5e-like arm in MJCF, written for swarmik's tests in the layout MuJoCo Menagerie uses
  (default classes, radians, quaternions, an attachment site), kinematics only.

  Kinematics: the published Universal Robots UR5e DH parameters (Universal Robots, "DH
  parameters for calculations of kinematics and dynamics"): d1 = 0.1625 m, a2 = -0.425 m,
  a3 = -0.3922 m, d4 = 0.1333 m, d5 = 0.0997 m, d6 = 0.0996 m; the shoulder and elbow
  offsets along y (0.138, -0.131, 0.127 m, summing to 0.134 m) as in the real arm's links.

  Licence: this file is part of swarmik (MIT OR Apache-2.0). It copies no Menagerie file.
-->
<mujoco model="ur5e_like">
  <compiler angle="radian" autolimits="true" boundmass="0.1" boundinertia="0.001"/>
  <default>
    <default class="ur5e">
      <joint axis="0 1 0" range="-6.28319 6.28319"/>
      <default class="size3_limited">
        <joint range="-3.1415 3.1415"/>
      </default>
      <site size="0.001" rgba="0.5 0.5 0.5 0.3" group="4"/>
    </default>
  </default>
  <worldbody>
    <light name="spotlight" mode="targetbodycom" target="wrist_2_link" pos="0 -1 2"/>
    <body name="base" quat="0 0 0 -1" childclass="ur5e">
      <geom type="cylinder" size="0.075 0.05"/>
      <body name="shoulder_link" pos="0 0 0.1625">
        <inertial mass="3.761" pos="0 0 0" diaginertia="0.0102675 0.0102675 0.00666"/>
        <joint name="shoulder_pan_joint" axis="0 0 1"/>
        <body name="upper_arm_link" pos="0 0.138 0" quat="1 0 1 0">
          <joint name="shoulder_lift_joint"/>
          <body name="forearm_link" pos="0 -0.131 0.425">
            <joint name="elbow_joint" class="size3_limited"/>
            <body name="wrist_1_link" pos="0 0 0.3922" quat="1 0 1 0">
              <joint name="wrist_1_joint"/>
              <body name="wrist_2_link" pos="0 0.127 0">
                <joint name="wrist_2_joint" axis="0 0 1"/>
                <body name="wrist_3_link" pos="0 0 0.0997">
                  <joint name="wrist_3_joint"/>
                  <site name="attachment_site" pos="0 0.0996 0" quat="-1 1 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="shoulder_pan" joint="shoulder_pan_joint"/>
  </actuator>
</mujoco>
