<!-- Chapter 5: differential-drive robot (obs_mujoco/chapters/ch05_mobile_robot/README.md). Chassis frame origin = axle midpoint at
     wheel-centre height; x forward, y left, z up. Wheels collide as spheres (a cylinder gives two
     contact points whose scrub torque blocks yaw); the casters are frictionless with contact
     priority and sit 0.5 mm above the ground. Robot only, so that Pinocchio can parse it; the
     scene ch05_diffdrive_scene.xml adds the moving deck. -->
<mujoco model="ddr_robot">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <default>
    <default class="wheel">
      <geom type="sphere" size="0.05" friction="1.0 0.005 0.0001" condim="3"
            solref="0.004 1" solimp="0.95 0.99 0.001"/>
      <joint type="hinge" axis="0 1 0" damping="0"/>
    </default>
    <default class="caster">
      <geom type="sphere" size="0.02" condim="1" priority="1" friction="0 0 0" solref="0.004 1"/>
    </default>
  </default>
  <worldbody>
    <body name="chassis" pos="0 0 0.05">
      <freejoint name="root"/>
      <inertial pos="0.02 0 0.03" mass="4.0" diaginertia="0.014533 0.031200 0.043333"/>
      <geom name="chassis_geom" type="box" size="0.15 0.10 0.03" pos="0 0 0.03" contype="0"
            conaffinity="0" rgba="0.2 0.5 0.8 1"/>
      <geom name="caster_front" class="caster" pos="0.12 0 -0.0295"/>
      <geom name="caster_rear" class="caster" pos="-0.12 0 -0.0295"/>
      <site name="imu" pos="0 0 0"/>
      <body name="wheel_R" pos="0 -0.12 0">
        <joint name="wheel_R" class="wheel"/>
        <inertial pos="0 0 0" mass="0.3" diaginertia="0.000203125 0.000375 0.000203125"/>
        <geom name="wheel_R_geom" class="wheel"/>
        <geom name="wheel_R_vis" type="cylinder" size="0.05 0.0125" zaxis="0 1 0" contype="0"
              conaffinity="0" rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="wheel_L" pos="0 0.12 0">
        <joint name="wheel_L" class="wheel"/>
        <inertial pos="0 0 0" mass="0.3" diaginertia="0.000203125 0.000375 0.000203125"/>
        <geom name="wheel_L_geom" class="wheel"/>
        <geom name="wheel_L_vis" type="cylinder" size="0.05 0.0125" zaxis="0 1 0" contype="0"
              conaffinity="0" rgba="0.1 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="tau_R" joint="wheel_R" gear="1" ctrlrange="-3 3"/>
    <motor name="tau_L" joint="wheel_L" gear="1" ctrlrange="-3 3"/>
  </actuator>
  <sensor>
    <framepos name="chassis_pos" objtype="site" objname="imu"/>
    <framequat name="chassis_quat" objtype="site" objname="imu"/>
    <gyro name="gyro" site="imu"/>
    <jointvel name="wR" joint="wheel_R"/>
    <jointvel name="wL" joint="wheel_L"/>
  </sensor>
</mujoco>
