<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="MotorPendulum" instantiationToken="{35316fd4-b904-385a-3d00-55c6fb750470}" description="Rigid pendulum driven through a DC motor with armature inductance: La x3' = v - Ra x3 - Kt x2, J x2' = Kt x3 - b x2 - m g l sin x1 (x1' = x2), with a 16-bit angle encoder; voltage held over each communication step, RK4" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="MotorPendulum" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="MotorPendulum" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="A/s">
      <BaseUnit s="-1" A="1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="H">
      <BaseUnit kg="1" m="2" s="-2" A="-2"/>
    </Unit>
    <Unit name="N.m/A">
      <BaseUnit kg="1" m="2" s="-2" A="-1"/>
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
    <Float64 name="v" valueReference="0" description="armature voltage, held constant over the communication step" causality="input" variability="continuous" unit="V" start="0"/>
    <Float64 name="x" valueReference="1" description="[1] pendulum angle q from the hanging position (rad); [2] pendulum velocity (rad/s); [3] armature current (A)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="J" valueReference="4" description="inertia about the axis (of the pendulum with the motor's rotor)" causality="parameter" variability="tunable" initial="exact" unit="kg.m2" start="0.006" min="0"/>
    <Float64 name="b" valueReference="5" description="viscous friction at the axis: torque -b x[2]" causality="parameter" variability="tunable" initial="exact" unit="N.m.s/rad" start="0.002" min="0"/>
    <Float64 name="m" valueReference="6" description="pendulum mass" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0.2" min="0"/>
    <Float64 name="g" valueReference="7" description="gravitational acceleration" causality="parameter" variability="tunable" initial="exact" unit="m/s2" start="9.81"/>
    <Float64 name="l" valueReference="8" description="distance from the axis to the centre of mass: gravity torque -m g l sin x[1]" causality="parameter" variability="tunable" initial="exact" unit="m" start="0.15" min="0"/>
    <Float64 name="Ra" valueReference="9" description="armature resistance" causality="parameter" variability="tunable" initial="exact" unit="Ohm" start="2" min="0"/>
    <Float64 name="La" valueReference="10" description="armature inductance (the electrical pole is Ra/La)" causality="parameter" variability="tunable" initial="exact" unit="H" start="0.002" min="0"/>
    <Float64 name="Kt" valueReference="11" description="torque constant, equal to the back-EMF constant (V.s/rad): torque Kt x[3], back EMF Kt x[2]" causality="parameter" variability="tunable" initial="exact" unit="N.m/A" start="0.25" min="0"/>
    <Float64 name="x0" valueReference="12" description="[1] initial angle (rad); [2] initial velocity (rad/s); [3] initial armature current (A)" causality="parameter" variability="fixed" initial="exact" start="0 0 0">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="maxInternalStep" valueReference="15" description="longest RK4 step; each communication step is split into equal steps no longer than this and no longer than 0.05 over the fastest rate of the plant (the electrical pole Ra/La: 5e-5 s by default)" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001" min="0"/>
    <Int32 name="encoderCounts" valueReference="1000" description="encoder counts per revolution: the measured angle y[1] is x[1] rounded to 2 pi / counts (default 65536, 16 bits; 0 = exact)" causality="parameter" variability="fixed" initial="exact" start="65536" min="0"/>
    <Enumeration name="velocitySensor" valueReference="1001" description="measured velocity: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles" causality="parameter" variability="fixed" initial="exact" declaredType="VelocitySensor" start="1"/>
    <Int32 name="noiseSeed" valueReference="1002" description="seed of the sensor-noise generator (same seed, same noise)" causality="parameter" variability="fixed" initial="exact" start="1" min="0"/>
    <Float64 name="velocityNoise" valueReference="16" description="standard deviation of the tachometer noise, per sample" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0" min="0"/>
    <Float64 name="y" valueReference="17" description="[1] measured angle (encoder) (rad); [2] measured velocity (rad/s)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="der(x)" valueReference="19" description="[1] derivative of the angle (rad/s); [2] angular acceleration (rad/s2); [3] derivative of the armature current (A/s)" causality="local" variability="continuous" initial="calculated" derivative="1">
      <Dimension start="3"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="17" dependencies=""/>
    <ContinuousStateDerivative valueReference="19"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="19"/>
  </ModelStructure>
</fmiModelDescription>
