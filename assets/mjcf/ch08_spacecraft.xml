<!-- Chapter 8: the microsatellite as one free body for the 3-D view and the MuJoCo cross-check
     no gravity, RK4, full inertia J_true = Jn + dJ (the reconstructed realisation [R],
     ordered Ixx Iyy Izz Ixy Ixz Iyz) about the body origin. Geoms are visual only (mass 0). -->
<mujoco model="ch08_spacecraft">
  <option timestep="0.01" gravity="0 0 0" integrator="RK4"/>
  <default>
    <geom contype="0" conaffinity="0" mass="0"/>
  </default>
  <worldbody>
    <body name="spacecraft">
      <freejoint name="attitude"/>
      <inertial pos="0 0 0" mass="30" fullinertia="3.420648 2.858952 1.628748 0.226248 -0.226248 0.226248"/>
      <geom name="bus" type="box" size="0.25 0.25 0.3" rgba="0.75 0.75 0.7 1"/>
      <geom name="panel_pos" type="box" size="0.5 0.01 0.25" pos="0.8 0 0" rgba="0.1 0.2 0.6 1"/>
      <geom name="panel_neg" type="box" size="0.5 0.01 0.25" pos="-0.8 0 0" rgba="0.1 0.2 0.6 1"/>
      <geom name="torquer_x" type="cylinder" size="0.02 0.2" pos="0 0.27 0" zaxis="1 0 0" rgba="0.8 0.4 0.1 1"/>
      <geom name="torquer_y" type="cylinder" size="0.02 0.2" pos="0.27 0 0.1" zaxis="0 1 0" rgba="0.8 0.4 0.1 1"/>
      <geom name="torquer_z" type="cylinder" size="0.02 0.2" pos="0.27 0.1 0" rgba="0.8 0.4 0.1 1"/>
      <site name="body_frame"/>
    </body>
  </worldbody>
</mujoco>
