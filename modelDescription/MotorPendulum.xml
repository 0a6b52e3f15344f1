<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MotorPendulum" guid="{35316fd4-b904-385a-3d00-55c6fb750470}" description="Rigid pendulum driven through a DC motor with armature inductance: La x3' = v - Ra x3 - Kt x2, J x2' = Kt x3 - b x2 - m g l sin x1 (x1' = x2), with a 16-bit angle encoder; voltage held over each communication step, RK4" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="MotorPendulum" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="MotorPendulum" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <SimpleType name="VelocitySensor">
      <Enumeration>
        <Item name="tachometer" value="1" description="true velocity plus white Gaussian noise of standard deviation velocityNoise"/>
        <Item name="encoderDifference" value="2" description="backward difference of the measured angles over the sample period"/>
      </Enumeration>
    </SimpleType>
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
    <ScalarVariable name="v" valueReference="0" description="armature voltage, held constant over the communication step" causality="input" variability="continuous">
      <Real unit="V" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x[1]" valueReference="1" description="pendulum angle q from the hanging position" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="x[2]" valueReference="2" description="pendulum velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="x[3]" valueReference="3" description="armature current" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="J" valueReference="4" description="inertia about the axis (of the pendulum with the motor's rotor)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="0.006" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="5" description="viscous friction at the axis: torque -b x[2]" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0.002" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="6" description="pendulum mass" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0.2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="7" description="gravitational acceleration" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="8" description="distance from the axis to the centre of mass: gravity torque -m g l sin x[1]" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" start="0.15" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Ra" valueReference="9" description="armature resistance" causality="parameter" variability="tunable" initial="exact">
      <Real unit="Ohm" start="2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="La" valueReference="10" description="armature inductance (the electrical pole is Ra/La)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="H" start="0.002" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Kt" valueReference="11" description="torque constant, equal to the back-EMF constant (V.s/rad): torque Kt x[3], back EMF Kt x[2]" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/A" start="0.25" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="x0[1]" valueReference="12" description="initial angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x0[2]" valueReference="13" description="initial velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x0[3]" valueReference="14" description="initial armature current" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="maxInternalStep" valueReference="15" description="longest RK4 step; each communication step is split into equal steps no longer than this and no longer than 0.05 over the fastest rate of the plant (the electrical pole Ra/La: 5e-5 s by default)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="encoderCounts" valueReference="0" description="encoder counts per revolution: the measured angle y[1] is x[1] rounded to 2 pi / counts (default 65536, 16 bits; 0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="65536"/>
    </ScalarVariable>
    <ScalarVariable name="velocitySensor" valueReference="1" description="measured velocity: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="VelocitySensor" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="noiseSeed" valueReference="2" description="seed of the sensor-noise generator (same seed, same noise)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="velocityNoise" valueReference="16" description="standard deviation of the tachometer noise, per sample" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="y[1]" valueReference="17" description="measured angle (encoder)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="y[2]" valueReference="18" description="measured velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(x[1])" valueReference="19" description="derivative of the angle" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="2"/>
    </ScalarVariable>
    <ScalarVariable name="der(x[2])" valueReference="20" description="angular acceleration" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="der(x[3])" valueReference="21" description="derivative of the armature current" causality="local" variability="continuous" initial="calculated">
      <Real unit="A/s" derivative="4"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="2"/>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
