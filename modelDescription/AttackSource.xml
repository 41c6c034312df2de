<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table in Rust by `cargo xtask model-description`; do not edit. -->
<fmiModelDescription fmiVersion="2.0" modelName="AttackSource" guid="{d8c9a1c8-0ebe-4039-9d2c-d2e19747d920}" description="False data injection on one signal: y_attacked = y + a, with the injected a as ground truth" generationTool="fmi-export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AttackSource" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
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
    <ScalarVariable name="kind" valueReference="1" description="Attack kind: 0=none, 1=bias, 2=ramp, 3=chirp, 4=sines, 5=squares, 6=noise, 7=replay" causality="parameter" variability="fixed">
      <Integer start="3" min="0" max="7"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="amplitude" valueReference="2" description="Amplitude A (bias offset, peak of chirp and sums, noise standard deviation)" causality="parameter" variability="fixed">
      <Real start="4" unit="m"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="f0" valueReference="3" description="Start frequency of the chirp; lowest frequency of sines/squares" causality="parameter" variability="fixed">
      <Real start="0.2" unit="Hz" min="0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="f1" valueReference="4" description="End frequency of the chirp; highest frequency of sines/squares" causality="parameter" variability="fixed">
      <Real start="2" unit="Hz" min="0"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="t_start" valueReference="5" description="Start of the injection" causality="parameter" variability="fixed">
      <Real start="3" unit="s"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="t_stop" valueReference="6" description="End of the injection (exclusive)" causality="parameter" variability="fixed">
      <Real start="10" unit="s"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="seed" valueReference="7" description="Seed of noise samples and of the phases of sines/squares" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="ramp_rate" valueReference="8" description="Slope of the ramp" causality="parameter" variability="fixed">
      <Real start="0.1" unit="m/s"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="components" valueReference="9" description="Number of components of sines/squares" causality="parameter" variability="fixed">
      <Integer start="3" min="1" max="64"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="replay_delay" valueReference="10" description="How far back replay reaches" causality="parameter" variability="fixed">
      <Real start="2" unit="s" min="0" max="3600"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="sample_period" valueReference="11" description="Sample period of the link (noise sample index and replay recording)" causality="parameter" variability="fixed">
      <Real start="0.05" unit="s" min="0.000001"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="y" valueReference="20" description="The genuine signal on the link" causality="input" variability="discrete">
      <Real start="0" unit="m"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="y_attacked" valueReference="30" description="The signal as it arrives: y + a" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="a" valueReference="31" description="The injected signal (ground truth for evaluation)" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="14" dependencies="13"/>
      <Unknown index="15" dependencies="13"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="14"/>
      <Unknown index="15"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
