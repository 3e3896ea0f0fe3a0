<mujoco model="shadowhand">
  <compiler angle="radian"/>

  <worldbody>
    <body name="forearm">
      <inertial pos="0 0 0.09" mass="3" diaginertia="1 1 1"/>
      <geom size="0.06 0.09" pos="0 0 0.09" type="cylinder"/>
      <body name="wrist" pos="0 -0.01 0.213">
        <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.1" diaginertia="0.148 0.12 0.0438"/>
        <joint name="WRJ2" pos="0 0 0" axis="0 1 0" range="-0.523599 0.174533" actuatorfrcrange="-5 5" damping="100.5"/>
        <geom size="0.01 0.01 0.01" type="box"/>
        <body name="palm" pos="0 0 0.034">
          <inertial pos="0 0 0.035" mass="0.3" diaginertia="0.5 0.5 0.3"/>
          <joint name="WRJ1" pos="0 0 0" axis="1 0 0" range="-0.785398 0.610865" actuatorfrcrange="-5 5" damping="100.5"/>
          <geom size="0.025 0.01 0.035" pos="0.005 0 0.035" type="box"/>
          <body name="ffknuckle" pos="0.033 0 0.095">
            <inertial pos="0 0 0" mass="0.008" diaginertia="1e-06 1e-06 1e-06"/>
            <joint name="FFJ4" pos="0 0 0" axis="0 -1 0" range="-0.436332 0.436332" actuatorfrcrange="-100 100" damping="50.5"/>
            <geom size="0.0025 0.0025 0.0025" type="box"/>
            <body name="ffproximal">
              <inertial pos="0 0 0.0225" mass="0.014" diaginertia="1e-06 1e-06 1e-06"/>
              <joint name="FFJ3" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
              <geom size="0.004 0.004 0.02" pos="0 0 0.025" type="box"/>
              <body name="ffmiddle" pos="0 0 0.045">
                <inertial pos="0 0 0.0125" mass="0.012" diaginertia="1e-06 1e-06 1e-06"/>
                <joint name="FFJ2" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                <geom size="0.004 0.004 0.0075" pos="0 0 0.0125" type="box"/>
                <body name="ffdistal" pos="0 0 0.025">
                  <inertial pos="0 0 0.013" mass="0.01" diaginertia="1e-06 1e-06 1e-06"/>
                  <joint name="FFJ1" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                </body>
              </body>
            </body>
          </body>
          <body name="mfknuckle" pos="0.011 0 0.099">
            <inertial pos="0 0 0" mass="0.008" diaginertia="1e-06 1e-06 1e-06"/>
            <joint name="MFJ4" pos="0 0 0" axis="0 -1 0" range="-0.436332 0.436332" actuatorfrcrange="-100 100" damping="50.5"/>
            <geom size="0.0025 0.0025 0.0025" type="box"/>
            <body name="mfproximal">
              <inertial pos="0 0 0.0225" mass="0.014" diaginertia="1e-06 1e-06 1e-06"/>
              <joint name="MFJ3" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
              <geom size="0.004 0.004 0.02" pos="0 0 0.025" type="box"/>
              <body name="mfmiddle" pos="0 0 0.045">
                <inertial pos="0 0 0.0125" mass="0.012" diaginertia="1e-06 1e-06 1e-06"/>
                <joint name="MFJ2" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                <geom size="0.004 0.004 0.0075" pos="0 0 0.0125" type="box"/>
                <body name="mfdistal" pos="0 0 0.025">
                  <inertial pos="0 0 0.013" mass="0.01" diaginertia="1e-06 1e-06 1e-06"/>
                  <joint name="MFJ1" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                </body>
              </body>
            </body>
          </body>
          <body name="rfknuckle" pos="-0.011 0 0.095">
            <inertial pos="0 0 0" mass="0.008" diaginertia="1e-06 1e-06 1e-06"/>
            <joint name="RFJ4" pos="0 0 0" axis="0 1 0" range="-0.436332 0.436332" actuatorfrcrange="-100 100" damping="50.5"/>
            <geom size="0.0025 0.0025 0.0025" type="box"/>
            <body name="rfproximal">
              <inertial pos="0 0 0.0225" mass="0.014" diaginertia="1e-06 1e-06 1e-06"/>
              <joint name="RFJ3" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
              <geom size="0.004 0.004 0.02" pos="0 0 0.025" type="box"/>
              <body name="rfmiddle" pos="0 0 0.045">
                <inertial pos="0 0 0.0125" mass="0.012" diaginertia="1e-06 1e-06 1e-06"/>
                <joint name="RFJ2" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                <geom size="0.004 0.004 0.0075" pos="0 0 0.0125" type="box"/>
                <body name="rfdistal" pos="0 0 0.025">
                  <inertial pos="0 0 0.013" mass="0.01" diaginertia="1e-06 1e-06 1e-06"/>
                  <joint name="RFJ1" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                </body>
              </body>
            </body>
          </body>
          <body name="lfmetacarpal" pos="-0.033 0 0.02071">
            <inertial pos="0 0 0.04" mass="0.075" diaginertia="0.1 0.1 0.1"/>
            <joint name="LFJ5" pos="0 0 0" axis="0.573576 0 0.819152" range="0 0.698132" actuatorfrcrange="-100 100" damping="50.5"/>
            <geom size="0.004 0.004 0.015" pos="0 0 0.04" type="box"/>
            <body name="lfknuckle" pos="0 0 0.06579">
              <inertial pos="0 0 0.06579" mass="0.008" diaginertia="0.1 0.1 0.1"/>
              <joint name="LFJ4" pos="0 0 0" axis="0 1 0" range="-0.436332 0.436332" actuatorfrcrange="-100 100" damping="50.5"/>
              <geom size="0.0025 0.0025 0.0025" type="box"/>
              <body name="lfproximal">
                <inertial pos="0 0 0.0225" mass="0.014" diaginertia="1e-06 1e-06 1e-06"/>
                <joint name="LFJ3" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                <geom size="0.004 0.004 0.02" pos="0 0 0.025" type="box"/>
                <body name="lfmiddle" pos="0 0 0.045">
                  <inertial pos="0 0 0.0125" mass="0.012" diaginertia="1e-06 1e-06 1e-06"/>
                  <joint name="LFJ2" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                  <geom size="0.004 0.004 0.0075" pos="0 0 0.0125" type="box"/>
                  <body name="lfdistal" pos="0 0 0.025">
                    <inertial pos="0 0 0.013" mass="0.01" diaginertia="1e-06 1e-06 1e-06"/>
                    <joint name="LFJ1" pos="0 0 0" axis="1 0 0" range="0 1.5708" actuatorfrcrange="-100 100" damping="50.5"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="thbase" pos="0.034 -0.0085 0.029" quat="0.92388 0 0.382683 0">
            <inertial pos="0 0 0" mass="0.01" diaginertia="1e-06 1e-06 1e-06"/>
            <joint name="THJ5" pos="0 0 0" axis="0 0 -1" range="-1.047 1.047" actuatorfrcrange="-100 100" damping="50.5"/>
            <geom size="0.0005 0.0005 0.0005" type="box"/>
            <body name="thproximal">
              <inertial pos="0 0 0.019" mass="0.016" diaginertia="0.1 0.1 0.1"/>
              <joint name="THJ4" pos="0 0 0" axis="1 0 0" range="0 1.309" actuatorfrcrange="-100 100" damping="50.5"/>
              <geom size="0.004 0.004 0.01" pos="0 0 0.019" type="box"/>
              <body name="thhub" pos="0 0 0.038">
                <inertial pos="0 0 0" mass="0.002" diaginertia="0.1 0.1 0.1"/>
                <joint name="THJ3" pos="0 0 0" axis="1 0 0" range="-0.2618 0.2618" actuatorfrcrange="-100 100" damping="50.5"/>
                <geom size="0.0005 0.0005 0.0005" type="box"/>
                <body name="thmiddle">
                  <inertial pos="0 0 0.016" mass="0.016" diaginertia="0.1 0.1 0.1"/>
                  <joint name="THJ2" pos="0 0 0" axis="0 -1 0" range="-0.5237 0.5237" actuatorfrcrange="-100 100" damping="50.5"/>
                  <geom size="0.004 0.004 0.0075" pos="0 0 0.016" type="box"/>
                  <body name="thdistal" pos="0 0 0.032" quat="0.707107 0 0 -0.707107">
                    <inertial pos="0 0 0.01375" mass="0.016" diaginertia="0.1 0.1 0.1"/>
                    <joint name="THJ1" pos="0 0 0" axis="1 0 0" range="0 1.571" actuatorfrcrange="-100 100" damping="50.5"/>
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
