<!-- Proof scenario of the testbed: a double pendulum in the vertical x-y plane (gravity -y,
     joint axes +z, q = 0 along +x). Parameters equal those of obs_mujoco/scenarios/demo.py
     (DoublePendulum); RK4 at 1 ms so that the ODE plant integrates the same equations. -->
<mujoco model="demo_double_pendulum">
  <option timestep="0.001" gravity="0 -9.81 0" integrator="RK4"/>
  <default>
    <joint type="hinge" axis="0 0 1" damping="0"/>
    <geom contype="0" conaffinity="0" rgba="0.3 0.5 0.8 1"/>
  </default>
  <worldbody>
    <geom name="base" type="box" size="0.04 0.04 0.04" rgba="0.4 0.4 0.4 1"/>
    <body name="link1">
      <joint name="q1"/>
      <inertial pos="0.25 0 0" mass="1.0" diaginertia="0.01 0.01 0.02"/>
      <geom name="link1" type="capsule" fromto="0 0 0 0.5 0 0" size="0.02"/>
      <body name="link2" pos="0.5 0 0">
        <joint name="q2"/>
        <inertial pos="0.2 0 0" mass="0.8" diaginertia="0.005 0.005 0.01"/>
        <geom name="link2" type="capsule" fromto="0 0 0 0.4 0 0" size="0.02"/>
        <geom name="tip" type="sphere" pos="0.4 0 0" size="0.03" mass="0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="tau1" joint="q1"/>
    <motor name="tau2" joint="q2"/>
  </actuator>
  <sensor>
    <jointpos name="q1" joint="q1"/>
    <jointpos name="q2" joint="q2"/>
    <jointvel name="q1_dot" joint="q1"/>
    <jointvel name="q2_dot" joint="q2"/>
  </sensor>
</mujoco>
