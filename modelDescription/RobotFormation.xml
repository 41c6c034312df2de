<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table in Rust by `cargo xtask model-description`; do not edit. -->
<fmiModelDescription fmiVersion="2.0" modelName="RobotFormation" guid="{3b584b71-fe48-d016-6be7-e2d531e86471}" description="Four differential-drive robots in leader-follower formation (distributed consensus), with position sensors, wheel odometry and every sensor and neighbour link as an input" generationTool="fmi-export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="RobotFormation" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events of the model, e.g. an attack alarm raised or cleared"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusError" description="Messages with status fmi2Error (always sent)"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal (always sent)"/>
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
      <Real start="0.05" unit="s"/>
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
    <ScalarVariable name="destination_x" valueReference="6" description="Destination, X (Table 4.4)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="destination_y" valueReference="7" description="Destination, Y (Table 4.4)" causality="parameter" variability="fixed">
      <Real start="7" unit="m"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="ref_speed" valueReference="8" description="Speed of the leader's reference point along the straight path" causality="parameter" variability="fixed">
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
    <ScalarVariable name="formation[1].bx" valueReference="16" description="Formation offset b of robot 1 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="formation[1].by" valueReference="17" description="Formation offset b of robot 1 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="formation[2].bx" valueReference="18" description="Formation offset b of robot 2 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="formation[2].by" valueReference="19" description="Formation offset b of robot 2 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="formation[3].bx" valueReference="20" description="Formation offset b of robot 3 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="formation[3].by" valueReference="21" description="Formation offset b of robot 3 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="formation[4].bx" valueReference="22" description="Formation offset b of robot 4 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="formation[4].by" valueReference="23" description="Formation offset b of robot 4 (B_t of eq 4.13)" causality="parameter" variability="fixed">
      <Real start="3" unit="m"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="robot[1].x" valueReference="100" description="Robot 1: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="robot[1].y" valueReference="101" description="Robot 1: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="robot[1].theta" valueReference="102" description="Robot 1: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="robot[1].x_meas" valueReference="103" description="Robot 1: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="robot[1].y_meas" valueReference="104" description="Robot 1: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="robot[1].vx_odom" valueReference="105" description="Robot 1: velocity along X from wheel odometry and heading (independent of the position sensor)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="robot[1].vy_odom" valueReference="106" description="Robot 1: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="robot[1].ref_x" valueReference="107" description="Robot 1: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="robot[1].ref_y" valueReference="108" description="Robot 1: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="robot[2].x" valueReference="110" description="Robot 2: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="robot[2].y" valueReference="111" description="Robot 2: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="robot[2].theta" valueReference="112" description="Robot 2: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="robot[2].x_meas" valueReference="113" description="Robot 2: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="robot[2].y_meas" valueReference="114" description="Robot 2: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="robot[2].vx_odom" valueReference="115" description="Robot 2: velocity along X from wheel odometry and heading (independent of the position sensor)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="robot[2].vy_odom" valueReference="116" description="Robot 2: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="robot[2].ref_x" valueReference="117" description="Robot 2: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="robot[2].ref_y" valueReference="118" description="Robot 2: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="robot[3].x" valueReference="120" description="Robot 3: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="robot[3].y" valueReference="121" description="Robot 3: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="robot[3].theta" valueReference="122" description="Robot 3: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="robot[3].x_meas" valueReference="123" description="Robot 3: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="robot[3].y_meas" valueReference="124" description="Robot 3: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="robot[3].vx_odom" valueReference="125" description="Robot 3: velocity along X from wheel odometry and heading (independent of the position sensor)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="robot[3].vy_odom" valueReference="126" description="Robot 3: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="robot[3].ref_x" valueReference="127" description="Robot 3: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="robot[3].ref_y" valueReference="128" description="Robot 3: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="robot[4].x" valueReference="130" description="Robot 4: true position along X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="robot[4].y" valueReference="131" description="Robot 4: true position along Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="robot[4].theta" valueReference="132" description="Robot 4: true heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="robot[4].x_meas" valueReference="133" description="Robot 4: position sensor, X (true position plus sensor noise)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="robot[4].y_meas" valueReference="134" description="Robot 4: position sensor, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="robot[4].vx_odom" valueReference="135" description="Robot 4: velocity along X from wheel odometry and heading (independent of the position sensor)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="robot[4].vy_odom" valueReference="136" description="Robot 4: velocity along Y from wheel odometry and heading" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="robot[4].ref_x" valueReference="137" description="Robot 4: reference point of the local controller, X" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="robot[4].ref_y" valueReference="138" description="Robot 4: reference point of the local controller, Y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="link[1,1].x" valueReference="1110" description="Position x of robot 1 as received by robot 1's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="link[1,1].y" valueReference="1111" description="Position y of robot 1 as received by robot 1's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="link[1,2].x" valueReference="1120" description="Position x of robot 1 as received by robot 2's controller (robot 1)" causality="input" variability="discrete">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="link[1,2].y" valueReference="1121" description="Position y of robot 1 as received by robot 2's controller (robot 1)" causality="input" variability="discrete">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="link[2,2].x" valueReference="1220" description="Position x of robot 2 as received by robot 2's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="43" unit="m"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="link[2,2].y" valueReference="1221" description="Position y of robot 2 as received by robot 2's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="link[3,2].x" valueReference="1320" description="Position x of robot 3 as received by robot 2's controller (robot 3)" causality="input" variability="discrete">
      <Real start="43" unit="m"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="link[3,2].y" valueReference="1321" description="Position y of robot 3 as received by robot 2's controller (robot 3)" causality="input" variability="discrete">
      <Real start="48" unit="m"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="link[4,2].x" valueReference="1420" description="Position x of robot 4 as received by robot 2's controller (robot 4)" causality="input" variability="discrete">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="link[4,2].y" valueReference="1421" description="Position y of robot 4 as received by robot 2's controller (robot 4)" causality="input" variability="discrete">
      <Real start="48" unit="m"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="link[1,3].x" valueReference="1130" description="Position x of robot 1 as received by robot 3's controller (robot 1)" causality="input" variability="discrete">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="link[1,3].y" valueReference="1131" description="Position y of robot 1 as received by robot 3's controller (robot 1)" causality="input" variability="discrete">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="link[2,3].x" valueReference="1230" description="Position x of robot 2 as received by robot 3's controller (robot 2)" causality="input" variability="discrete">
      <Real start="43" unit="m"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="link[2,3].y" valueReference="1231" description="Position y of robot 2 as received by robot 3's controller (robot 2)" causality="input" variability="discrete">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="link[3,3].x" valueReference="1330" description="Position x of robot 3 as received by robot 3's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="43" unit="m"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="link[3,3].y" valueReference="1331" description="Position y of robot 3 as received by robot 3's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="48" unit="m"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="link[4,3].x" valueReference="1430" description="Position x of robot 4 as received by robot 3's controller (robot 4)" causality="input" variability="discrete">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 78 -->
    <ScalarVariable name="link[4,3].y" valueReference="1431" description="Position y of robot 4 as received by robot 3's controller (robot 4)" causality="input" variability="discrete">
      <Real start="48" unit="m"/>
    </ScalarVariable>
    <!-- 79 -->
    <ScalarVariable name="link[1,4].x" valueReference="1140" description="Position x of robot 1 as received by robot 4's controller (robot 1)" causality="input" variability="discrete">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 80 -->
    <ScalarVariable name="link[1,4].y" valueReference="1141" description="Position y of robot 1 as received by robot 4's controller (robot 1)" causality="input" variability="discrete">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 81 -->
    <ScalarVariable name="link[2,4].x" valueReference="1240" description="Position x of robot 2 as received by robot 4's controller (robot 2)" causality="input" variability="discrete">
      <Real start="43" unit="m"/>
    </ScalarVariable>
    <!-- 82 -->
    <ScalarVariable name="link[2,4].y" valueReference="1241" description="Position y of robot 2 as received by robot 4's controller (robot 2)" causality="input" variability="discrete">
      <Real start="45" unit="m"/>
    </ScalarVariable>
    <!-- 83 -->
    <ScalarVariable name="link[3,4].x" valueReference="1340" description="Position x of robot 3 as received by robot 4's controller (robot 3)" causality="input" variability="discrete">
      <Real start="43" unit="m"/>
    </ScalarVariable>
    <!-- 84 -->
    <ScalarVariable name="link[3,4].y" valueReference="1341" description="Position y of robot 3 as received by robot 4's controller (robot 3)" causality="input" variability="discrete">
      <Real start="48" unit="m"/>
    </ScalarVariable>
    <!-- 85 -->
    <ScalarVariable name="link[4,4].x" valueReference="1440" description="Position x of robot 4 as received by robot 4's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="40" unit="m"/>
    </ScalarVariable>
    <!-- 86 -->
    <ScalarVariable name="link[4,4].y" valueReference="1441" description="Position y of robot 4 as received by robot 4's controller (its own position sensor)" causality="input" variability="discrete">
      <Real start="48" unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
