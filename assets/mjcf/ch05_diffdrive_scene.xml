<!-- Chapter 5 scene: the robot on a deck that translates in the plane (two slide joints driven
     by stiff velocity actuators), so that a lateral drift of the ground is the chapter's
     disturbance d (obs_mujoco/chapters/ch05_mobile_robot/README.md). -->
<mujoco model="ddr_scene">
  <include file="ch05_diffdrive.xml"/>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <body name="deck">
      <joint name="deck_x" type="slide" axis="1 0 0"/>
      <joint name="deck_y" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 -0.025" mass="500" diaginertia="1e5 1e5 2e5"/>
      <geom name="deck_geom" type="box" size="30 30 0.025" pos="0 0 -0.025"
            friction="1.0 0.005 0.0001" condim="3" rgba="0.85 0.85 0.8 1"/>
    </body>
  </worldbody>
  <actuator>
    <velocity name="deck_vx" joint="deck_x" kv="50000" ctrlrange="-5 5"/>
    <velocity name="deck_vy" joint="deck_y" kv="50000" ctrlrange="-5 5"/>
  </actuator>
</mujoco>
