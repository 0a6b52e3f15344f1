<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FlexibleJoint" guid="{3a598b8a-cf6c-ff4e-e089-aefcb1f9a05f}" description="Single-link flexible-joint arm, Eq. (27), with time-varying link mass; torque held over each communication step, RK4" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="FlexibleJoint" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="FlexibleJoint" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <ScalarVariable name="u" valueReference="0" description="motor torque, held constant over the communication step" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x[1]" valueReference="1" description="link angle q1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="x[2]" valueReference="2" description="link velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="x[3]" valueReference="3" description="motor angle q2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="x[4]" valueReference="4" description="motor velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="M" valueReference="5" description="current link mass M(t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="I" valueReference="6" description="link inertia about the joint axis" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="0.03" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="J" valueReference="7" description="rotor inertia" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="0.004" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="8" description="distance from the joint axis to the link centre of mass" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="9" description="gravitational acceleration" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" start="9.8"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="10" description="true joint stiffness" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="31" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="M0" valueReference="11" description="mean link mass" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0.2687" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Mamp" valueReference="12" description="amplitude of the link-mass variation M(t) = M0 + Mamp sin(Mfreq t)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="Mfreq" valueReference="13" description="angular frequency of the link-mass variation" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" start="9.42477796076938"/>
    </ScalarVariable>
    <ScalarVariable name="x0[1]" valueReference="14" description="initial link angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.5235987755982988"/>
    </ScalarVariable>
    <ScalarVariable name="x0[2]" valueReference="15" description="initial link velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x0[3]" valueReference="16" description="initial motor angle (default: the spring holds gravity at x0[1] = pi/6)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.5660707110821698"/>
    </ScalarVariable>
    <ScalarVariable name="x0[4]" valueReference="17" description="initial motor velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="maxInternalStep" valueReference="18" description="longest RK4 step; each communication step is split into equal steps no longer than this" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="linkEncoderCounts" valueReference="0" description="link encoder counts per revolution: the measured link angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="motorEncoderCounts" valueReference="1" description="motor encoder counts per revolution: the measured motor angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="velocitySensor" valueReference="2" description="measured velocities: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="VelocitySensor" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="noiseSeed" valueReference="3" description="seed of the sensor-noise generator (same seed, same noise)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="velocityNoise" valueReference="19" description="standard deviation of the tachometer noise on both velocities, per sample" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="y[1]" valueReference="20" description="measured link angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="y[2]" valueReference="21" description="measured link velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="y[3]" valueReference="22" description="measured motor angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="y[4]" valueReference="23" description="measured motor velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(x[1])" valueReference="24" description="derivative of the link angle" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="2"/>
    </ScalarVariable>
    <ScalarVariable name="der(x[2])" valueReference="25" description="link acceleration" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="der(x[3])" valueReference="26" description="derivative of the motor angle" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="4"/>
    </ScalarVariable>
    <ScalarVariable name="der(x[4])" valueReference="27" description="motor acceleration" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="5"/>
    </ScalarVariable>
    <ScalarVariable name="bLink" valueReference="28" description="viscous friction on the link: torque -bLink x2" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="bMotor" valueReference="29" description="viscous friction on the motor: torque -bMotor x4" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="tauCoulomb" valueReference="30" description="Coulomb friction on the motor, smooth: torque -tauCoulomb tanh(x4 / coulombVelocity)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="coulombVelocity" valueReference="31" description="velocity scale of the smooth Coulomb friction (the tanh reaches 76 % of tauCoulomb at this speed)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" start="0.01" min="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="2"/>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="5" dependencies="5"/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
