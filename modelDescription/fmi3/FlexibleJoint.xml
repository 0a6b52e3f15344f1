<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FlexibleJoint" instantiationToken="{3a598b8a-cf6c-ff4e-e089-aefcb1f9a05f}" description="Single-link flexible-joint arm, Eq. (27), with time-varying link mass; torque held over each communication step, RK4" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="FlexibleJoint" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="FlexibleJoint" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="VelocitySensor">
      <Item name="tachometer" value="1" description="true velocity plus white Gaussian noise of standard deviation velocityNoise"/>
      <Item name="encoderDifference" value="2" description="backward difference of the measured angles over the sample period"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="warnings"/>
    <Category name="logStatusDiscard" description="discarded steps (e.g. the closed loop diverged)"/>
    <Category name="logStatusError" description="errors: illegal call sequences, bad arguments, refused parameters"/>
    <Category name="logStatusFatal" description="fatal errors (an internal panic was caught)"/>
    <Category name="logCalls" description="a trace line for every fmi2 function call"/>
    <Category name="logAll" description="all of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="3000" description="simulation time" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" description="motor torque, held constant over the communication step" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="x" valueReference="1" description="[1] link angle q1 (rad); [2] link velocity (rad/s); [3] motor angle q2 (rad); [4] motor velocity (rad/s)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="M" valueReference="5" description="current link mass M(t)" causality="output" variability="continuous" initial="calculated" unit="kg"/>
    <Float64 name="I" valueReference="6" description="link inertia about the joint axis" causality="parameter" variability="tunable" initial="exact" unit="kg.m2" start="0.03" min="0"/>
    <Float64 name="J" valueReference="7" description="rotor inertia" causality="parameter" variability="tunable" initial="exact" unit="kg.m2" start="0.004" min="0"/>
    <Float64 name="L" valueReference="8" description="distance from the joint axis to the link centre of mass" causality="parameter" variability="tunable" initial="exact" unit="m" start="1" min="0"/>
    <Float64 name="g" valueReference="9" description="gravitational acceleration" causality="parameter" variability="tunable" initial="exact" unit="m/s2" start="9.8"/>
    <Float64 name="k" valueReference="10" description="true joint stiffness" causality="parameter" variability="tunable" initial="exact" unit="N.m/rad" start="31" min="0"/>
    <Float64 name="M0" valueReference="11" description="mean link mass" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0.2687" min="0"/>
    <Float64 name="Mamp" valueReference="12" description="amplitude of the link-mass variation M(t) = M0 + Mamp sin(Mfreq t)" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0.15"/>
    <Float64 name="Mfreq" valueReference="13" description="angular frequency of the link-mass variation" causality="parameter" variability="tunable" initial="exact" unit="rad/s" start="9.42477796076938"/>
    <Float64 name="x0" valueReference="14" description="[1] initial link angle (rad); [2] initial link velocity (rad/s); [3] initial motor angle (default: the spring holds gravity at x0[1] = pi/6) (rad); [4] initial motor velocity (rad/s)" causality="parameter" variability="fixed" initial="exact" start="0.5235987755982988 0 0.5660707110821698 0">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="maxInternalStep" valueReference="18" description="longest RK4 step; each communication step is split into equal steps no longer than this" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001" min="0"/>
    <Int32 name="linkEncoderCounts" valueReference="1000" description="link encoder counts per revolution: the measured link angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact" start="0" min="0"/>
    <Int32 name="motorEncoderCounts" valueReference="1001" description="motor encoder counts per revolution: the measured motor angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact" start="0" min="0"/>
    <Enumeration name="velocitySensor" valueReference="1002" description="measured velocities: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles" causality="parameter" variability="fixed" initial="exact" declaredType="VelocitySensor" start="1"/>
    <Int32 name="noiseSeed" valueReference="1003" description="seed of the sensor-noise generator (same seed, same noise)" causality="parameter" variability="fixed" initial="exact" start="1" min="0"/>
    <Float64 name="velocityNoise" valueReference="19" description="standard deviation of the tachometer noise on both velocities, per sample" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0" min="0"/>
    <Float64 name="y" valueReference="20" description="[1] measured link angle (rad); [2] measured link velocity (rad/s); [3] measured motor angle (rad); [4] measured motor velocity (rad/s)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="der(x)" valueReference="24" description="[1] derivative of the link angle (rad/s); [2] link acceleration (rad/s2); [3] derivative of the motor angle (rad/s); [4] motor acceleration (rad/s2)" causality="local" variability="continuous" initial="calculated" derivative="1">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="bLink" valueReference="28" description="viscous friction on the link: torque -bLink x2" causality="parameter" variability="tunable" initial="exact" unit="N.m.s/rad" start="0" min="0"/>
    <Float64 name="bMotor" valueReference="29" description="viscous friction on the motor: torque -bMotor x4" causality="parameter" variability="tunable" initial="exact" unit="N.m.s/rad" start="0" min="0"/>
    <Float64 name="tauCoulomb" valueReference="30" description="Coulomb friction on the motor, smooth: torque -tauCoulomb tanh(x4 / coulombVelocity)" causality="parameter" variability="tunable" initial="exact" unit="N.m" start="0" min="0"/>
    <Float64 name="coulombVelocity" valueReference="31" description="velocity scale of the smooth Coulomb friction (the tanh reaches 76 % of tauCoulomb at this speed)" causality="parameter" variability="tunable" initial="exact" unit="rad/s" start="0.01" min="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="20" dependencies=""/>
    <ContinuousStateDerivative valueReference="24"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="24"/>
  </ModelStructure>
</fmiModelDescription>
