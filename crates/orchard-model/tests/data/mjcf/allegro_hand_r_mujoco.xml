<mujoco model="allegro_hand">
  <compiler angle="radian"/>

  <worldbody>
    <body name="base_link">
      <inertial pos="0 0 0" quat="0.987446 0.00473958 0.156184 0.0231006" mass="0.416858" diaginertia="0.00146439 0.0012098 0.000533689"/>
      <body name="mf1" pos="0 0 0.0166">
        <inertial pos="0 0 0" quat="0.999987 0.00268104 0.00348413 0.00243885" mass="0.0113501" diaginertia="2.70079e-06 2.05786e-06 1.27128e-06"/>
        <joint name="jmf1" pos="0 0 0" axis="0 0 1" range="-0.57 0.57" actuatorfrcrange="-10 10"/>
        <body name="mf2">
          <inertial pos="0 0 0" quat="0.511773 0.50721 0.488471 0.492161" mass="0.0711891" diaginertia="7.80402e-05 7.66613e-05 6.93906e-06"/>
          <joint name="jmf2" pos="0 0 0" axis="0 1 0" range="-0.296 1.71" actuatorfrcrange="-10 10"/>
          <body name="mf3" pos="0 0 0.054" quat="0.707105 0 -0.707108 0">
            <inertial pos="0 0 0" quat="0.507214 0.511 0.481375 0.499891" mass="0.0375886" diaginertia="2.94282e-05 2.81825e-05 3.82984e-06"/>
            <joint name="jmf3" pos="0 0 0" axis="0 1 0" range="-0.274 1.809" actuatorfrcrange="-10 10"/>
            <body name="mf4" pos="0.0384 0 0">
              <inertial pos="0 0 0" quat="0.500812 0.504317 0.496601 0.498237" mass="0.00943011" diaginertia="2.17962e-06 1.55903e-06 1.21164e-06"/>
              <joint name="jmf4" pos="0 0 0" axis="0 1 0" range="-0.327 1.718" actuatorfrcrange="-10 10"/>
              <body name="mf5" pos="0.0157 0 0">
                <inertial pos="0 0 0" quat="0.5 0.5 0.5 0.5" mass="0.0166543" diaginertia="3.85026e-06 3.85026e-06 1.47028e-06"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="pf1" pos="0 -0.045098 0.014293" quat="0.999048 0.0436194 0 0">
        <inertial pos="0 0 0" quat="0.999987 0.00268104 0.00348413 0.00243885" mass="0.0113501" diaginertia="2.70079e-06 2.05786e-06 1.27128e-06"/>
        <joint name="jpf1" pos="0 0 0" axis="0 0 1" range="-0.57 0.57" actuatorfrcrange="-10 10"/>
        <body name="pf2">
          <inertial pos="0 0 0" quat="0.511773 0.50721 0.488471 0.492161" mass="0.0711891" diaginertia="7.80402e-05 7.66613e-05 6.93906e-06"/>
          <joint name="jpf2" pos="0 0 0" axis="0 1 0" range="-0.296 1.71" actuatorfrcrange="-10 10"/>
          <body name="pf3" pos="0 0 0.054" quat="0.707105 0 -0.707108 0">
            <inertial pos="0 0 0" quat="0.507214 0.511 0.481375 0.499891" mass="0.0375886" diaginertia="2.94282e-05 2.81825e-05 3.82984e-06"/>
            <joint name="jpf3" pos="0 0 0" axis="0 1 0" range="-0.274 1.809" actuatorfrcrange="-10 10"/>
            <body name="pf4" pos="0.0384 0 0">
              <inertial pos="0 0 0" quat="0.500812 0.504317 0.496601 0.498237" mass="0.00943011" diaginertia="2.17962e-06 1.55903e-06 1.21164e-06"/>
              <joint name="jpf4" pos="0 0 0" axis="0 1 0" range="-0.327 1.718" actuatorfrcrange="-10 10"/>
              <body name="pf5" pos="0.0157 0 0">
                <inertial pos="0 0 0" quat="0.5 0.5 0.5 0.5" mass="0.0166543" diaginertia="3.85026e-06 3.85026e-06 1.47028e-06"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="if1" pos="0 0.045098 0.014293" quat="0.999048 -0.0436194 0 0">
        <inertial pos="0 0 0" quat="0.999987 0.00268104 0.00348413 0.00243885" mass="0.0113501" diaginertia="2.70079e-06 2.05786e-06 1.27128e-06"/>
        <joint name="jif1" pos="0 0 0" axis="0 0 1" range="-0.57 0.57" actuatorfrcrange="-10 10"/>
        <body name="if2">
          <inertial pos="0 0 0" quat="0.511773 0.50721 0.488471 0.492161" mass="0.0711891" diaginertia="7.80402e-05 7.66613e-05 6.93906e-06"/>
          <joint name="jif2" pos="0 0 0" axis="0 1 0" range="-0.296 1.71" actuatorfrcrange="-10 10"/>
          <body name="if3" pos="0 0 0.054" quat="0.707105 0 -0.707108 0">
            <inertial pos="0 0 0" quat="0.507214 0.511 0.481375 0.499891" mass="0.0375886" diaginertia="2.94282e-05 2.81825e-05 3.82984e-06"/>
            <joint name="jif3" pos="0 0 0" axis="0 1 0" range="-0.274 1.809" actuatorfrcrange="-10 10"/>
            <body name="if4" pos="0.0384 0 0">
              <inertial pos="0 0 0" quat="0.500812 0.504317 0.496601 0.498237" mass="0.00943011" diaginertia="2.17962e-06 1.55903e-06 1.21164e-06"/>
              <joint name="jif4" pos="0 0 0" axis="0 1 0" range="-0.327 1.718" actuatorfrcrange="-10 10"/>
              <body name="if5" pos="0.0157 0 0">
                <inertial pos="0 0 0" quat="0.5 0.5 0.5 0.5" mass="0.0166543" diaginertia="3.85026e-06 3.85026e-06 1.47028e-06"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="th1" pos="-0.0182 0.016958 -0.0723" quat="0.999048 -0.0436194 0 0">
        <inertial pos="0 0 0" quat="0.482949 0.855619 -0.157215 -0.0997976" mass="0.0798099" diaginertia="5.05817e-05 4.8639e-05 1.7824e-05"/>
        <joint name="jth1" pos="0 0 0" axis="0 0 -1" range="0.36357 1.4968" actuatorfrcrange="-10 10"/>
        <body name="th2" pos="0.005 0.055189 0">
          <inertial pos="0 0 0" quat="0.999987 0.00268104 0.00348413 0.00243884" mass="0.0113501" diaginertia="2.70079e-06 2.05786e-06 1.27128e-06"/>
          <joint name="jth2" pos="0 0 0" axis="0 1 0" range="-0.205043 1.13" actuatorfrcrange="-10 10"/>
          <body name="th3">
            <inertial pos="0 0 0" quat="0.525235 0.50184 0.485539 0.486351" mass="0.0402067" diaginertia="2.1851e-05 2.02903e-05 4.2785e-06"/>
            <joint name="jth3" pos="0 0 0" axis="1 0 0" range="-0.2897 1.633" actuatorfrcrange="-10 10"/>
            <body name="th4" pos="0 0.051204 0">
              <inertial pos="0 0 0" quat="0.517275 0.50485 0.492797 0.484463" mass="0.0407501" diaginertia="1.65004e-05 1.5477e-05 3.91654e-06"/>
              <joint name="jth4" pos="0 0 0" axis="1 0 0" range="-0.2622 1.81991" actuatorfrcrange="-10 10"/>
              <body name="th5" pos="0 0.0313 0" quat="0.737276 0 -0.675592 0">
                <inertial pos="0 0 0" quat="0.5 0.5 0.5 0.5" mass="0.0166543" diaginertia="3.85026e-06 3.85026e-06 1.47028e-06"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
