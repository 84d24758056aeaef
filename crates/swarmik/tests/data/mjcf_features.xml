<!-- A test model of the MJCF features swarmik reads: intrinsic Euler angles in degrees,
     axisangle, xyaxes, zaxis, joint positions off the body origin, a joint reference, two
     joints in one body, a slide joint, nested default classes and childclass, sites with
     default orientations. Part of swarmik (MIT OR Apache-2.0). -->
<mujoco model="features">
  <compiler angle="degree" eulerseq="zyx" boundmass="0.1" boundinertia="0.001"/>
  <default>
    <joint range="-170 170"/>
    <default class="a">
      <joint axis="1 0 0"/>
      <site quat="0.7071067811865476 0 0.7071067811865476 0"/>
      <default class="b">
        <joint axis="0 1 1" range="-90 120"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="root" pos="0.1 -0.2 0.3" euler="30 -20 10">
      <joint name="h1" axis="0 0 1" pos="0.05 0 0" ref="15"/>
      <body name="l2" pos="0.3 0 0.1" axisangle="1 1 0 40" childclass="a">
        <joint name="h2"/>
        <joint name="h3" class="b" pos="0 0.02 0.03"/>
        <body name="l3" pos="0 0.25 0" xyaxes="0 1 0 -1 0 0.2">
          <joint name="s1" type="slide" axis="0.3 0.4 1" range="-0.1 0.2" ref="0.05"/>
          <body name="l4" pos="0.2 0 0.05" zaxis="1 -1 2">
            <joint name="h4" class="b"/>
            <site name="tip" pos="0.1 0.02 -0.03"/>
            <site name="tip2" pos="0.0 0.05 0.1" euler="10 20 30"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
