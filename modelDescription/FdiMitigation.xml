<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table in Rust by `cargo xtask model-description`; do not edit. -->
<fmiModelDescription fmiVersion="2.0" modelName="FdiMitigation" guid="{df84078e-de81-7eaf-637b-195480e56a90}" description="Online mitigation of false data injection on a measured signal: forecasts the signal from trusted history, detects the injection from the residual, outputs the corrected signal" generationTool="fmi-export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FdiMitigation" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"></Unit>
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
    <ScalarVariable name="sample_period" valueReference="1" description="Sampling period Ts of the measured signal: one sample per period" causality="parameter" variability="fixed">
      <Real start="0.05" unit="s" min="0.000001"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="ar_order" valueReference="2" description="Order p of the least-squares AR forecaster (on increments)" causality="parameter" variability="fixed">
      <Integer start="2" min="0" max="8"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="window" valueReference="3" description="Rows of trusted history the forecaster is fitted on (the paper's window k)" causality="parameter" variability="fixed">
      <Integer start="60" min="1" max="100000"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="use_aux_rate" valueReference="4" description="Dead-reckon with aux_rate (the rate of the measured quantity from an independent source, e.g. wheel odometry) and enable the drift test. The rate must be the measured quantity's derivative: a gain error beyond rate_tolerance hands the run over to signal only (README, &quot;With odometry, a rate with a scale error&quot;)" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="mode" valueReference="5" description="0=gated (trusted history, residual gate), 1=paper (literal eqs 3.15-3.16)" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="forecaster" valueReference="15" description="0=least_squares (AR(p)/ARX), 1=learned_stack (Stage I + eq 3.13 selection among the base models in resources/models), 2..9=one base model alone (numbers of selected_model); the learned ones read the signal only, sigma = running RMS of their residuals" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="9"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="cusum_drift" valueReference="6" description="CUSUM drift kappa, in residual standard deviations" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="cusum_threshold" valueReference="7" description="CUSUM decision threshold h, in residual standard deviations" causality="parameter" variability="fixed">
      <Real start="6"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="jump_threshold" valueReference="8" description="A single residual beyond this many standard deviations raises the alarm at once" causality="parameter" variability="fixed">
      <Real start="6"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="clear_threshold" valueReference="9" description="Consistency band for clearing the alarm, in residual standard deviations" causality="parameter" variability="fixed">
      <Real start="3"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="clear_samples" valueReference="10" description="Consecutive consistent samples that clear the alarm" causality="parameter" variability="fixed">
      <Integer start="10" min="1" max="100000"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="residual_floor" valueReference="11" description="Lower bound of the residual standard deviation, in signal units" causality="parameter" variability="fixed">
      <Real start="0.001"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="drift_horizon" valueReference="13" description="Samples in alarm after which the clearing band has widened by sqrt(2) (allows for the drift of a free-running forecast)" causality="parameter" variability="fixed">
      <Real start="100"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="drift_window" valueReference="14" description="Horizon in samples of the drift test (measurement against the forecast chained over this many samples); used only with use_aux_rate, 0 = off" causality="parameter" variability="fixed">
      <Integer start="20" min="0" max="10000"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="max_mitigation" valueReference="16" description="Longest an alarm may last; after it the output follows degraded_policy and status reports 2 (degraded) until the measurement is consistent with itself again. 0 = unbounded (a free run may then extrapolate for ever)" causality="parameter" variability="fixed">
      <Real start="5" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="max_dead_reckoning" valueReference="23" description="With use_aux_rate: longest an alarm may last (the forecast is dead reckoning from aux_rate, whose error grows only with the rate's own error); 0 = unbounded (default)" causality="parameter" variability="fixed">
      <Real start="0" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="reckon_horizon" valueReference="25" description="With use_aux_rate: time constant of the long-horizon dead reckoning (aux_rate integrated, pulled towards trusted measurements with this time constant); a measurement back in agreement with it ends an alarm, e.g. one raised by the end of a drift that came in too slowly to be seen. 0 = off" causality="parameter" variability="fixed">
      <Real start="20" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="rate_tolerance" valueReference="27" description="With use_aux_rate: the relative gain error of aux_rate (its motion against y_measured's, fitted on trusted samples) above which the rate is taken as miscalibrated: a warning is logged and the rest of the run is mitigated signal only. 0 = never" causality="parameter" variability="fixed">
      <Real start="0.005" unit="1" min="0"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="gain_band" valueReference="29" description="With use_aux_rate: the largest relative gain error of aux_rate the alarm's dead reckoning allows for (0 = off; at most 0.5; the default 0.005 is rate_tolerance's default, the errors the rate's check lets pass). In alarm the output is kept within a band about the dead reckoning, that error (or what the rate's check has not excluded, if less) times the motion integrated since the alarm began, plus as much again up to clear_threshold times the noise's spread: while the true value lies in the band, the output is no farther from it than y_measured is, so a miscalibrated rate cannot carry the output away. On an exact rate it lets long attacks through, as the band grows with the motion (README, With odometry, a rate with a scale error)" causality="parameter" variability="fixed">
      <Real start="0.005" unit="1" min="0" max="0.5"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="reckon_test_horizon" valueReference="28" description="With use_aux_rate: time constant of the reckoning test's dead reckoning (aux_rate integrated, pulled towards trusted measurements with this time constant); the measurement against it, less what a gain error of aux_rate not yet excluded by the rate's check could explain over the motion it integrated, feeds a CUSUM that raises the alarm on a drift too slow for the drift test (above all on a robot at rest) and holds it while the drift lasts. 0 = off" causality="parameter" variability="fixed">
      <Real start="3" unit="s" min="0"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="degraded_policy" valueReference="17" description="What the output does once an alarm outlasted max_mitigation: 0 = pass the measurement through (as without mitigation), 1 = hold the last output" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="rate_limit" valueReference="18" description="Signal only: the largest rate (per second) the plant can give the measured quantity; an increment beyond it cannot end an alarm. Default: the robots' speed bound wheel_radius*wheel_speed_max = 2 m/s. 0 = no bound" causality="parameter" variability="fixed">
      <Real start="2" min="0"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="accel_limit" valueReference="24" description="Signal only: the acceleration (per second squared) the plausibility envelope allows the measured quantity beyond its motion before an alarm; in alarm the output is kept no farther from any value in the envelope than the measurement is (a measurement inside it passes, an attack larger than it is removed). 0 = no envelope (the output is the free run)" causality="parameter" variability="fixed">
      <Real start="0.5" min="0"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="follow_at_plant_pace" valueReference="38" description="Signal only, with the envelope: in alarm the envelope judges the measurement as followed no faster than the plant can move (between standing and the free run's speed, widened by accel_limit times the time since the alarm and by the noise of one increment or, where larger, pace_floor), so that the output moves no faster than the plant could and an attack's fast swings reach it only at that pace; a measurement beyond the envelope by more than its width is judged as measured, and the pace starts again from the output; false = the measurement itself, the rule before this release, with max_mitigation 2 s (README, &quot;Followed at the plant's pace&quot;)" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="pace_floor" valueReference="39" description="Signal only, followed at the plant's pace: the least rate (per second) at which the output may move towards the measurement in alarm, whatever the envelope's speeds and the noise of one increment allow. Default 3, 1.5 times rate_limit's 2 m/s: a measurement sweeping at the plant's top speed with noise on top is followed without a lag that builds up; rate_limit's 2 is the floor before this release (README, &quot;The pace's floor&quot;). 0 = no floor" causality="parameter" variability="fixed">
      <Real start="3" min="0"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="pass_wideband" valueReference="41" description="Signal only, followed at the plant's pace: an alarm found wideband (noise-like: the measurement changes side of the free run at 40 % or more of its samples, or half or more of its increments are beyond the plant's step and turn sign) passes the measurement instead of clamping it symmetrically about the free run; the plant low-passes zero-mean noise. An alarm raised within 10 samples (0.5 s at 20 Hz) of an accepted level shift is taken as wideband from its first sample. False (default) = the clamp; with y_reference connected, relative_pass_wideband applies instead" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="relative_rate_limit" valueReference="42" description="Signal only, once y_reference is connected (non-zero): rate_limit for the difference y_measured - y_reference. Default 4: two robots of 2 m/s each change their difference at up to 4 m/s (README, &quot;Relative links&quot;). 0 = no bound" causality="parameter" variability="fixed">
      <Real start="4" min="0"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="relative_pass_wideband" valueReference="43" description="Signal only, once y_reference is connected (non-zero): pass_wideband for the difference y_measured - y_reference. Default true: on the campaign's links between robots the clamp did harm in noise attacks that passing does not (README, &quot;Relative links&quot;)" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="trend_window" valueReference="19" description="Signal only: trusted samples whose straight-line slope a free run extrapolates" causality="parameter" variability="fixed">
      <Integer start="20" min="2" max="100000"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="level_shift" valueReference="22" description="Signal only, a jump after which the measurement moves as before: 0 = accept it once the two samples after the jump move as the plant can (the jump's sample and the next pass meanwhile: the end of an undetected ramp is taken at once, so nothing is made worse than without mitigation; a bias passes), 1 = remove it until the measurement returns (biases removed; the end of an undetected ramp is held off too, which makes that run worse)" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="warmup" valueReference="12" description="Samples before the detector may act" causality="parameter" variability="fixed">
      <Integer start="20" min="0" max="100000"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="classifier_steps" valueReference="26" description="Learned forecasters: samples each Stage I classification is spread over (its classifier run in as many parts of about equal arithmetic, one per sample from the one that completes the image); the level found applies from the sample after the last part. 1 = at once, as offline" causality="parameter" variability="fixed">
      <Integer start="3" min="1" max="6"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="y_measured" valueReference="20" description="The measurement as received, possibly compromised; NaN or Inf is treated as an untrusted sample" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="aux_rate" valueReference="21" description="Rate of the measured quantity from an independent source (per second), used when use_aux_rate" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="y_reference" valueReference="40" description="A trusted reading that moves with y_measured, e.g. the receiving robot's own position sensor (same axis) where y_measured is a neighbour's position: the mitigation works on y_measured - y_reference, and y_corrected adds it back. 0 (unconnected) = on y_measured itself. From its first non-zero value on, the difference is mitigated on relative_rate_limit and relative_pass_wideband instead of rate_limit and pass_wideband, and aux_rate is the difference's rate. A non-finite value stands for the last finite one (README, &quot;Relative links&quot;)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="y_corrected" valueReference="30" description="The corrected measurement: y_measured when trusted, the forecast when not; never NaN" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="attack_estimate" valueReference="31" description="The injected signal removed, y_measured - y_corrected (0 when trusted or for a non-finite input)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="alarm" valueReference="32" description="True while the measurement is not trusted" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="complexity_level" valueReference="33" description="Stage I complexity level 1..3 (learned_stack); 0 = not classified yet or least_squares" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="confidence" valueReference="34" description="Top normalised confidence score of the Stage I classifier; 0 when not classified" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="selected_model" valueReference="35" description="Forecaster in use: 1 = least-squares AR(p)/ARX; learned_stack: 0 = mean of the fallback models (eq 3.13), 2 = GRU, 3 = LSTM, 4 = CNN-LSTM, 5 = ResNet-50-LSTM, 6 = Xception-LSTM, 7 = AR(p) fitted on the window, 8 = persistence, 9 = the straight line of the newest samples (in the sets that carry it)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="residual_score" valueReference="36" description="Normalised residual (y_measured - forecast) / sigma of the current sample" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="status" valueReference="37" description="0 = trusted (the measurement passes), 1 = mitigating (alarm: the output is the correction), 2 = degraded (the alarm outlasted max_mitigation: the output follows degraded_policy), 3 = warming up" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="37" dependencies="34 35 36"/>
      <Unknown index="38" dependencies="34 35 36"/>
      <Unknown index="39" dependencies="34 35 36"/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies="34 35 36"/>
      <Unknown index="44" dependencies="34 35 36"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
