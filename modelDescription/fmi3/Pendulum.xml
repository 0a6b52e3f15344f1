<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Pendulum" instantiationToken="{66d55190-23e6-6f9a-fc8a-30bdb5156cc6}" description="Motor-driven rigid pendulum J x2' = u - b x2 - m g l sin x1 (x1' = x2), with a 16-bit angle encoder; torque held over each communication step, RK4" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Pendulum" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="Pendulum" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64 name="u" valueReference="0" description="torque on the pendulum's axis, held constant over the communication step" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="x" valueReference="1" description="[1] pendulum angle q from the hanging position (rad); [2] pendulum velocity (rad/s)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="J" valueReference="3" description="inertia about the axis (of the pendulum with the motor's rotor)" causality="parameter" variability="tunable" initial="exact" unit="kg.m2" start="0.006" min="0"/>
    <Float64 name="b" valueReference="4" description="viscous friction at the axis: torque -b x[2]" causality="parameter" variability="tunable" initial="exact" unit="N.m.s/rad" start="0.002" min="0"/>
    <Float64 name="m" valueReference="5" description="pendulum mass" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0.2" min="0"/>
    <Float64 name="g" valueReference="6" description="gravitational acceleration" causality="parameter" variability="tunable" initial="exact" unit="m/s2" start="9.81"/>
    <Float64 name="l" valueReference="7" description="distance from the axis to the centre of mass: gravity torque -m g l sin x[1]" causality="parameter" variability="tunable" initial="exact" unit="m" start="0.15" min="0"/>
    <Float64 name="x0" valueReference="8" description="[1] initial angle (rad); [2] initial velocity (rad/s)" causality="parameter" variability="fixed" initial="exact" start="0 0">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="maxInternalStep" valueReference="10" description="longest RK4 step; each communication step is split into equal steps no longer than this (and no longer than 0.05 over the fastest rate of the plant)" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001" min="0"/>
    <Int32 name="encoderCounts" valueReference="1000" description="encoder counts per revolution: the measured angle y[1] is x[1] rounded to 2 pi / counts (default 65536, 16 bits; 0 = exact)" causality="parameter" variability="fixed" initial="exact" start="65536" min="0"/>
    <Enumeration name="velocitySensor" valueReference="1001" description="measured velocity: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles" causality="parameter" variability="fixed" initial="exact" declaredType="VelocitySensor" start="1"/>
    <Int32 name="noiseSeed" valueReference="1002" description="seed of the sensor-noise generator (same seed, same noise)" causality="parameter" variability="fixed" initial="exact" start="1" min="0"/>
    <Float64 name="velocityNoise" valueReference="11" description="standard deviation of the tachometer noise, per sample" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0" min="0"/>
    <Float64 name="y" valueReference="12" description="[1] measured angle (encoder) (rad); [2] measured velocity (rad/s)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="der(x)" valueReference="14" description="[1] derivative of the angle (rad/s); [2] angular acceleration (rad/s2)" causality="local" variability="continuous" initial="calculated" derivative="1">
      <Dimension start="2"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="12" dependencies=""/>
    <ContinuousStateDerivative valueReference="14"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="14"/>
  </ModelStructure>
</fmiModelDescription>
