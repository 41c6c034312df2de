<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table in Rust by `cargo xtask model-description`; do not edit. -->
<fmiModelDescription fmiVersion="2.0" modelName="RobotFormation" guid="{be82e2d6-9c35-0545-bf53-0d66a49a108c}" description="Four differential-drive robots in leader-follower formation (distributed consensus), with position sensors, wheel odometry and every sensor and neighbour link as an input" generationTool="fmi-export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="RobotFormation" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events of the model, e.g. an attack alarm raised or cleared (with loggingOn)"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning (with loggingOn)"/>
    <Category name="logStatusError" description="Messages with status fmi2Error (sent unless this category is switched off by name)"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal (sent unless this category is switched off by name)"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="15" stepSize="0.05"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="wheel_radius" valueReference="1" description="Wheel radius R (Table 4.4)" causality="parameter" variability="fixed">
      <Real start="0.1" unit="m" min="0.000001"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="wheelbase" valueReference="2" description="Wheelbase O (Table 4.4)" causality="parameter" variability="fixed">
      <Real start="0.5" unit="m" min="0.000001"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="sample_period" valueReference="3" description="Sampling period Ts of the controllers (Table 4.4)" causality="parameter" variability="fixed">
      <Real start="0.05" unit="s" min="0.000001"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="start_x" valueReference="4" description="Initial leader position, X (Table 4.4)" causality="parameter" variability="fixed">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="start_y" valueReference="5" description="Initial leader position, Y (Table 4.4)" causality="parameter" variability="fixed">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="destination_x" valueReference="6" description="Destination, X (Table 4.4; route 0)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="destination_y" valueReference="7" description="Destination, Y (Table 4.4; route 0)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="ref_speed" valueReference="8" description="Speed of the leader's reference point along the straight path (route 0)" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="wheel_speed_max" valueReference="9" description="Wheel angular speed limit" causality="parameter" variability="fixed">
      <Real start="20" unit="rad/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="consensus_gain" valueReference="10" description="Consensus gain k of the offset-form update (eqs 4.12-4.13)" causality="parameter" variability="fixed">
      <Real start="1" unit="1/s" min="0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="consensus_integral_gain" valueReference="11" description="Integral gain k_I of the consensus (removes the lag behind a moving leader; 0 gives the plain offset form)" causality="parameter" variability="fixed">
      <Real start="0.25" unit="1/s2" min="0"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="position_gain" valueReference="12" description="Local controller: gain on the position error" causality="parameter" variability="fixed">
      <Real start="1" unit="1/s" min="0"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="heading_gain" valueReference="13" description="Local controller: gain on the heading error" causality="parameter" variability="fixed">
      <Real start="4" unit="1/s" min="0"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="noise_std" valueReference="14" description="Standard deviation of the Gaussian position-sensor noise" causality="parameter" variability="fixed">
      <Real start="0" unit="m" min="0"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="seed" valueReference="15" description="Seed of the sensor noise" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="odometry_scale" valueReference="33" description="Scale error of the wheel odometry: vx_odom and vy_odom are this times the true velocity (1 = exact; 0.98 = a wheel radius taken 2 % too small)" causality="parameter" variability="fixed">
      <Real start="1" unit="1" min="0.000001"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="limit_desired_speed" valueReference="35" description="Local controller: limit the desired speed to the top speed (wheel_radius times wheel_speed_max) before the heading law, so that a reference point far off keeps the turn towards it (default). false = the wheel limit alone: both wheels scaled alike, the path's curvature kept, which under a desired speed far above the top speed leaves almost no turn, and a follower driven far off can drive away for good (README, &quot;Further draws&quot;)" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="route" valueReference="30" description="Route of the leader's reference; waypoints (dx, dy) in m relative to start_x/start_y, routes 1-5 ramp the speed with route_accel and stop at the end. 0 straight: start to destination at ref_speed from t = 0 (the paper). 1 stop_and_dwell: (-12,0) dwell 8 s, (-12,-10) dwell 6 s, (-26,-10) dwell 10 s, (-26,-19), 0.7 m/s, about 94 s. 2 turns: (-12,0), (-12,-10), (-19,-17), (-25,-11), (-35,-11) at 0.7 m/s, no dwell (90 deg left, 45 right, 90 right, 45 left), about 73 s. 3 speed_changes: straight to (-6,0), (-20,0), (-44,0), (-52,0) at 0.3, 0.7, 1.2, 0.5 m/s, about 78 s. 4 patrol: patrol_laps (7) laps of the 20 m x 12 m rectangle (-20,0), (-20,-12) at 1 m/s, (0,-12) at 0.5 m/s, (0,0) at 1 m/s, 5 s dwell per lap, about 635 s with 7 laps. 5 custom: waypoint[1..waypoint_count] (absolute)." causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="5"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="route_accel" valueReference="31" description="Acceleration limit of the leader's reference speed on routes 1-5 (start from rest, speed changes, braking to rest at every dwell and at the end)" causality="parameter" variability="fixed">
      <Real start="0.5" unit="m/s2" min="0.000001"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="patrol_laps" valueReference="34" description="Route 4 (patrol): laps of the rectangle, each about 90.7 s with a 5 s dwell at its end (7: about 635 s; 318: a working day of 8 h)" causality="parameter" variability="fixed">
      <Integer start="7" min="1" max="100000"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="waypoint_count" valueReference="32" description="Route 5 (custom): number of waypoints after the start" causality="parameter" variability="fixed">
      <Integer start="1" min="1" max="8"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="waypoint[1].x" valueReference="40" description="Route 5 (custom), waypoint 1: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="waypoint[1].y" valueReference="41" description="Route 5 (custom), waypoint 1: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="waypoint[1].speed" valueReference="42" description="Route 5 (custom), waypoint 1: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="waypoint[1].dwell" valueReference="43" description="Route 5 (custom), waypoint 1: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="waypoint[2].x" valueReference="44" description="Route 5 (custom), waypoint 2: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="waypoint[2].y" valueReference="45" description="Route 5 (custom), waypoint 2: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="waypoint[2].speed" valueReference="46" description="Route 5 (custom), waypoint 2: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="waypoint[2].dwell" valueReference="47" description="Route 5 (custom), waypoint 2: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="waypoint[3].x" valueReference="48" description="Route 5 (custom), waypoint 3: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="waypoint[3].y" valueReference="49" description="Route 5 (custom), waypoint 3: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="waypoint[3].speed" valueReference="50" description="Route 5 (custom), waypoint 3: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="waypoint[3].dwell" valueReference="51" description="Route 5 (custom), waypoint 3: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="waypoint[4].x" valueReference="52" description="Route 5 (custom), waypoint 4: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="waypoint[4].y" valueReference="53" description="Route 5 (custom), waypoint 4: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="waypoint[4].speed" valueReference="54" description="Route 5 (custom), waypoint 4: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="waypoint[4].dwell" valueReference="55" description="Route 5 (custom), waypoint 4: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="waypoint[5].x" valueReference="56" description="Route 5 (custom), waypoint 5: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="waypoint[5].y" valueReference="57" description="Route 5 (custom), waypoint 5: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="waypoint[5].speed" valueReference="58" description="Route 5 (custom), waypoint 5: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="waypoint[5].dwell" valueReference="59" description="Route 5 (custom), waypoint 5: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="waypoint[6].x" valueReference="60" description="Route 5 (custom), waypoint 6: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="waypoint[6].y" valueReference="61" description="Route 5 (custom), waypoint 6: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="waypoint[6].speed" valueReference="62" description="Route 5 (custom), waypoint 6: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="waypoint[6].dwell" valueReference="63" description="Route 5 (custom), waypoint 6: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="waypoint[7].x" valueReference="64" description="Route 5 (custom), waypoint 7: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="waypoint[7].y" valueReference="65" description="Route 5 (custom), waypoint 7: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="waypoint[7].speed" valueReference="66" description="Route 5 (custom), waypoint 7: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="waypoint[7].dwell" valueReference="67" description="Route 5 (custom), waypoint 7: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="waypoint[8].x" valueReference="68" description="Route 5 (custom), waypoint 8: position along X (absolute)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="waypoint[8].y" valueReference="69" description="Route 5 (custom), waypoint 8: position along Y (absolute)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="waypoint[8].speed" valueReference="70" description="Route 5 (custom), waypoint 8: speed of the leg arriving at it" causality="parameter" variability="fixed">
      <Real start="0.7" unit="m/s" min="0.000001"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="waypoint[8].dwell" valueReference="71" description="Route 5 (custom), waypoint 8: time the reference stands still at it (ignored at the last waypoint)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="formation[1].bx" valueReference="16" description="Formation offset b of robot 1 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="formation[1].by" valueReference="17" description="Formation offset b of robot 1 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="formation[2].bx" valueReference="18" description="Formation offset b of robot 2 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="formation[2].by" valueReference="19" description="Formation offset b of robot 2 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="formation[3].bx" valueReference="20" description="Formation offset b of robot 3 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="formation[3].by" valueReference="21" description="Formation offset b of robot 3 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="formation[4].bx" valueReference="22" description="Formation offset b of robot 4 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="formation[4].by" valueReference="23" description="Formation offset b of robot 4 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="robot[1].x" valueReference="100" description="Robot 1: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="robot[1].y" valueReference="101" description="Robot 1: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="robot[1].theta" valueReference="102" description="Robot 1: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="robot[1].x_meas" valueReference="103" description="Robot 1: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="robot[1].y_meas" valueReference="104" description="Robot 1: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="robot[1].vx_odom" valueReference="105" description="Robot 1: velocity along X from wheel odometry and heading (independent of the position sensor; odometry_scale times the true one)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="robot[1].vy_odom" valueReference="106" description="Robot 1: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="robot[1].ref_x" valueReference="107" description="Robot 1: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="robot[1].ref_y" valueReference="108" description="Robot 1: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="robot[2].x" valueReference="110" description="Robot 2: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="robot[2].y" valueReference="111" description="Robot 2: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="robot[2].theta" valueReference="112" description="Robot 2: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="robot[2].x_meas" valueReference="113" description="Robot 2: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="robot[2].y_meas" valueReference="114" description="Robot 2: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="robot[2].vx_odom" valueReference="115" description="Robot 2: velocity along X from wheel odometry and heading (independent of the position sensor; odometry_scale times the true one)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 78 -->
    <ScalarVariable name="robot[2].vy_odom" valueReference="116" description="Robot 2: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 79 -->
    <ScalarVariable name="robot[2].ref_x" valueReference="117" description="Robot 2: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 80 -->
    <ScalarVariable name="robot[2].ref_y" valueReference="118" description="Robot 2: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 81 -->
    <ScalarVariable name="robot[3].x" valueReference="120" description="Robot 3: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 82 -->
    <ScalarVariable name="robot[3].y" valueReference="121" description="Robot 3: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 83 -->
    <ScalarVariable name="robot[3].theta" valueReference="122" description="Robot 3: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 84 -->
    <ScalarVariable name="robot[3].x_meas" valueReference="123" description="Robot 3: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 85 -->
    <ScalarVariable name="robot[3].y_meas" valueReference="124" description="Robot 3: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 86 -->
    <ScalarVariable name="robot[3].vx_odom" valueReference="125" description="Robot 3: velocity along X from wheel odometry and heading (independent of the position sensor; odometry_scale times the true one)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 87 -->
    <ScalarVariable name="robot[3].vy_odom" valueReference="126" description="Robot 3: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 88 -->
    <ScalarVariable name="robot[3].ref_x" valueReference="127" description="Robot 3: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 89 -->
    <ScalarVariable name="robot[3].ref_y" valueReference="128" description="Robot 3: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 90 -->
    <ScalarVariable name="robot[4].x" valueReference="130" description="Robot 4: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 91 -->
    <ScalarVariable name="robot[4].y" valueReference="131" description="Robot 4: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 92 -->
    <ScalarVariable name="robot[4].theta" valueReference="132" description="Robot 4: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 93 -->
    <ScalarVariable name="robot[4].x_meas" valueReference="133" description="Robot 4: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 94 -->
    <ScalarVariable name="robot[4].y_meas" valueReference="134" description="Robot 4: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 95 -->
    <ScalarVariable name="robot[4].vx_odom" valueReference="135" description="Robot 4: velocity along X from wheel odometry and heading (independent of the position sensor; odometry_scale times the true one)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 96 -->
    <ScalarVariable name="robot[4].vy_odom" valueReference="136" description="Robot 4: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 97 -->
    <ScalarVariable name="robot[4].ref_x" valueReference="137" description="Robot 4: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 98 -->
    <ScalarVariable name="robot[4].ref_y" valueReference="138" description="Robot 4: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 99 -->
    <ScalarVariable name="link[1,1].x" valueReference="1110" description="Position x of robot 1 as received by robot 1's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="40" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 100 -->
    <ScalarVariable name="link[1,1].y" valueReference="1111" description="Position y of robot 1 as received by robot 1's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="45" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 101 -->
    <ScalarVariable name="link[1,2].x" valueReference="1120" description="Position x of robot 1 as received by robot 2's controller (robot 1)" causality="input" variability="discrete">
      <Real start="40" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 102 -->
    <ScalarVariable name="link[1,2].y" valueReference="1121" description="Position y of robot 1 as received by robot 2's controller (robot 1)" causality="input" variability="discrete">
      <Real start="45" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 103 -->
    <ScalarVariable name="link[2,2].x" valueReference="1220" description="Position x of robot 2 as received by robot 2's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="43" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 104 -->
    <ScalarVariable name="link[2,2].y" valueReference="1221" description="Position y of robot 2 as received by robot 2's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="45" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 105 -->
    <ScalarVariable name="link[3,2].x" valueReference="1320" description="Position x of robot 3 as received by robot 2's controller (robot 3)" causality="input" variability="discrete">
      <Real start="43" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 106 -->
    <ScalarVariable name="link[3,2].y" valueReference="1321" description="Position y of robot 3 as received by robot 2's controller (robot 3)" causality="input" variability="discrete">
      <Real start="48" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 107 -->
    <ScalarVariable name="link[4,2].x" valueReference="1420" description="Position x of robot 4 as received by robot 2's controller (robot 4)" causality="input" variability="discrete">
      <Real start="40" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 108 -->
    <ScalarVariable name="link[4,2].y" valueReference="1421" description="Position y of robot 4 as received by robot 2's controller (robot 4)" causality="input" variability="discrete">
      <Real start="48" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 109 -->
    <ScalarVariable name="link[1,3].x" valueReference="1130" description="Position x of robot 1 as received by robot 3's controller (robot 1)" causality="input" variability="discrete">
      <Real start="40" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 110 -->
    <ScalarVariable name="link[1,3].y" valueReference="1131" description="Position y of robot 1 as received by robot 3's controller (robot 1)" causality="input" variability="discrete">
      <Real start="45" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 111 -->
    <ScalarVariable name="link[2,3].x" valueReference="1230" description="Position x of robot 2 as received by robot 3's controller (robot 2)" causality="input" variability="discrete">
      <Real start="43" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 112 -->
    <ScalarVariable name="link[2,3].y" valueReference="1231" description="Position y of robot 2 as received by robot 3's controller (robot 2)" causality="input" variability="discrete">
      <Real start="45" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 113 -->
    <ScalarVariable name="link[3,3].x" valueReference="1330" description="Position x of robot 3 as received by robot 3's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="43" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 114 -->
    <ScalarVariable name="link[3,3].y" valueReference="1331" description="Position y of robot 3 as received by robot 3's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="48" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 115 -->
    <ScalarVariable name="link[4,3].x" valueReference="1430" description="Position x of robot 4 as received by robot 3's controller (robot 4)" causality="input" variability="discrete">
      <Real start="40" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 116 -->
    <ScalarVariable name="link[4,3].y" valueReference="1431" description="Position y of robot 4 as received by robot 3's controller (robot 4)" causality="input" variability="discrete">
      <Real start="48" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 117 -->
    <ScalarVariable name="link[1,4].x" valueReference="1140" description="Position x of robot 1 as received by robot 4's controller (robot 1)" causality="input" variability="discrete">
      <Real start="40" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 118 -->
    <ScalarVariable name="link[1,4].y" valueReference="1141" description="Position y of robot 1 as received by robot 4's controller (robot 1)" causality="input" variability="discrete">
      <Real start="45" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 119 -->
    <ScalarVariable name="link[2,4].x" valueReference="1240" description="Position x of robot 2 as received by robot 4's controller (robot 2)" causality="input" variability="discrete">
      <Real start="43" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 120 -->
    <ScalarVariable name="link[2,4].y" valueReference="1241" description="Position y of robot 2 as received by robot 4's controller (robot 2)" causality="input" variability="discrete">
      <Real start="45" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 121 -->
    <ScalarVariable name="link[3,4].x" valueReference="1340" description="Position x of robot 3 as received by robot 4's controller (robot 3)" causality="input" variability="discrete">
      <Real start="43" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 122 -->
    <ScalarVariable name="link[3,4].y" valueReference="1341" description="Position y of robot 3 as received by robot 4's controller (robot 3)" causality="input" variability="discrete">
      <Real start="48" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 123 -->
    <ScalarVariable name="link[4,4].x" valueReference="1440" description="Position x of robot 4 as received by robot 4's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="40" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <!-- 124 -->
    <ScalarVariable name="link[4,4].y" valueReference="1441" description="Position y of robot 4 as received by robot 4's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="48" unit="m" min="-1000000" max="1000000"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="97" dependencies=""/>
      <Unknown index="98" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
