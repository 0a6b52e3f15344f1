<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="TsFuzzyMrac" instantiationToken="{0e98394a-2a8e-f3e3-58a1-cfd04838badb}" description="Adaptive Takagi-Sugeno fuzzy model-reference controller (PDC with Lyapunov-based gain adaptation) for a flexible-joint arm; sampled-data at controlPeriod: one sample per period, longer steps refused, shorter steps hold the torque" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="TsFuzzyMrac" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Unit name="rad/s3">
      <BaseUnit s="-3" rad="1"/>
    </Unit>
    <Unit name="rad/s4">
      <BaseUnit s="-4" rad="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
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
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="FuzzyModel">
      <Item name="EFM" value="1" description="exact sector model, 2 rules (sin x1 = (mu1 + mu2 alpha) x1 on |x1| &lt;= Omega)"/>
      <Item name="LFM" value="2" description="linearization model, 3 rules at x1 = -pi, 0, pi"/>
    </EnumerationType>
    <EnumerationType name="Estimator">
      <Item name="ESO" value="1" description="extended-state observer fed by the measured link angle (robust to sensor noise)"/>
      <Item name="differences" value="2" description="backward differences of the measured link velocity (exact sensors only)"/>
      <Item name="encoders" value="3" description="observers on both sides of the joint fed by both encoders (and the tachometers when useTachometers), stiffness identified online, lumped terms compensated"/>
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
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="3000" description="simulation time" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="0" description="[1] measured link angle (rad); [2] measured link velocity (rad/s); [3] measured motor angle (rad); [4] measured motor velocity (rad/s)" causality="input" variability="continuous" start="0 0 0 0">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="qd" valueReference="4" description="desired link angle" causality="input" variability="continuous" unit="rad" start="0"/>
    <Float64 name="qd_d1" valueReference="5" description="first derivative of qd (0 if unknown)" causality="input" variability="continuous" unit="rad/s" start="0"/>
    <Float64 name="qd_d2" valueReference="6" description="second derivative of qd (0 if unknown)" causality="input" variability="continuous" unit="rad/s2" start="0"/>
    <Float64 name="qd_d3" valueReference="7" description="third derivative of qd (0 if unknown)" causality="input" variability="continuous" unit="rad/s3" start="0"/>
    <Float64 name="qd_d4" valueReference="8" description="fourth derivative of qd (0 if unknown)" causality="input" variability="continuous" unit="rad/s4" start="0"/>
    <Float64 name="u" valueReference="9" description="motor torque to apply over the step that follows the sample" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="xm" valueReference="10" description="[1] reference-model link angle (rad); [2] reference-model link velocity (rad/s); [3] reference-model link acceleration (rad/s2); [4] reference-model link jerk (rad/s3)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="e1" valueReference="14" description="tracking error x1 - xm1 at the last sample" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="V" valueReference="15" description="tracking part e'Pe of the Lyapunov function at the last sample" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="K" valueReference="16" description="[j,i]: feedback gain of rule j on link-side coordinate zi (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="3"/>
      <Dimension start="4"/>
    </Float64>
    <Float64 name="Lg" valueReference="28" description="[i]: feed-forward gain of rule i on r" causality="output" variability="continuous" initial="calculated">
      <Dimension start="3"/>
    </Float64>
    <Enumeration name="fuzzyModel" valueReference="1000" description="TS rule base: 1 = EFM (exact sector, 2 rules), 2 = LFM (linearization, 3 rules)" causality="parameter" variability="fixed" initial="exact" declaredType="FuzzyModel" start="1"/>
    <Boolean name="adaptive" valueReference="2000" description="adapt the PDC gains online; false = fixed nominal-gain PDC baseline" causality="parameter" variability="tunable" initial="exact" start="true"/>
    <Float64 name="omega0" valueReference="31" description="reference-model speed: characteristic polynomial s^4 + 5w s^3 + 10w^2 s^2 + 10w^3 s + 4w^4 (w = 1 is the paper's Eq. 39)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="40" min="0" max="80"/>
    <Float64 name="gammaBar" valueReference="32" description="normalised adaptation gain; the law uses gamma = gammaBar omega0^5 / bhat" causality="parameter" variability="tunable" initial="exact" start="300" min="0"/>
    <Float64 name="sigma" valueReference="33" description="sigma-modification rate pulling the gains toward their initial values" causality="parameter" variability="tunable" initial="exact" unit="1/s" start="0.1" min="0"/>
    <Boolean name="normalized" valueReference="2001" description="divide the adaptive law by 1 + z'Gphi z + gr r^2 (normalised gradient)" causality="parameter" variability="tunable" initial="exact" start="true"/>
    <Float64 name="Q1" valueReference="34" description="[1] Q1 diagonal entry 1 of the Lyapunov equation A1'P1 + P1A1 = -Q1 (omega0 = 1 model); [2] Q1 diagonal entry 2; [3] Q1 diagonal entry 3; [4] Q1 diagonal entry 4" causality="parameter" variability="fixed" initial="exact" start="1 1 1 1" min="0">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="Ihat" valueReference="38" description="nominal link inertia for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.03" min="0"/>
    <Float64 name="Jhat" valueReference="39" description="nominal rotor inertia for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.004" min="0"/>
    <Float64 name="Lhat" valueReference="40" description="nominal centre-of-mass distance for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="m" start="1" min="0"/>
    <Float64 name="ghat" valueReference="41" description="nominal gravity for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="m/s2" start="9.8" min="0"/>
    <Float64 name="Mhat" valueReference="42" description="nominal link mass for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.2687" min="0"/>
    <Float64 name="khat" valueReference="43" description="nominal joint stiffness for the initial gains (the paper's k(0) = 28)" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="28" min="0"/>
    <Float64 name="Omega" valueReference="44" description="EFM sector half-width: alpha = sin(Omega)/Omega, must lie in (0, pi)" causality="parameter" variability="fixed" initial="exact" unit="rad" start="2.85" min="0" max="3.141592653589793"/>
    <Float64 name="uMax" valueReference="45" description="torque limit: u is clamped to [-uMax, uMax]" causality="parameter" variability="tunable" initial="exact" unit="N.m" start="10" min="0"/>
    <Boolean name="referenceFromPlant" valueReference="2002" description="start the reference model at the measured [x1, x2, 0, 0] instead of at [qd, qd_d1, qd_d2, qd_d3], so e(0) = 0 and the reference model itself carries the arm to qd" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Enumeration name="estimator" valueReference="1001" description="source of the link acceleration and jerk: 1 = extended-state observer on the measured link angle, 2 = backward differences of the measured link velocity, 3 = observers on both encoders with the stiffness identified online (default)" causality="parameter" variability="fixed" initial="exact" declaredType="Estimator" start="3"/>
    <Float64 name="esoBandwidth" valueReference="46" description="ESO bandwidth: its error poles sit near this value (faster tracks the disturbance better and passes more encoder noise)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="150" min="0" max="600"/>
    <Float64 name="esoStiffness" valueReference="47" description="upper bound of the true joint stiffness; the ESO input gain is esoStiffness/(Ihat Jhat) and must not underestimate the true one" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="40" min="0"/>
    <Boolean name="disturbanceCompensation" valueReference="2003" description="subtract the ESO's lumped-disturbance estimate fHat/b0 from the torque" causality="parameter" variability="tunable" initial="exact" start="false"/>
    <Float64 name="zHat" valueReference="48" description="[1] link angle used by the law (the measured one) (rad); [2] estimated link velocity (rad/s); [3] estimated link acceleration (rad/s2); [4] estimated link jerk (rad/s3)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="fHat" valueReference="52" description="ESO estimate of the lumped disturbance in the link jerk's derivative (0 with differences)" causality="output" variability="continuous" initial="calculated" unit="rad/s4"/>
    <Float64 name="controlPeriod" valueReference="53" description="sample period the controller is designed for; a communication step longer than it is refused, shorter steps hold the torque between samples" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001" min="0" max="0.002"/>
    <Float64 name="observerBandwidth" valueReference="54" description="bandwidth of the two joint-side observers of estimator 3: faster follows the lumped terms better and passes more encoder noise into the torque" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="105" min="0" max="600"/>
    <Float64 name="tachometerNoise" valueReference="55" description="standard deviation of the tachometer noise per sample, used when useTachometers (0 = exact)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.01" min="0"/>
    <Float64 name="angleNoise" valueReference="56" description="standard deviation of the angle measurements (2.77e-5 rad: the quantisation of a 16-bit encoder); only its ratio to tachometerNoise matters" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0.0000277" min="0"/>
    <Float64 name="kMin" valueReference="57" description="lower physical bound of the joint stiffness: the identified kEstimate stays in [kMin, kMax]" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="5" min="0"/>
    <Float64 name="kMax" valueReference="58" description="upper physical bound of the joint stiffness" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="120" min="0"/>
    <Float64 name="identificationBandwidth" valueReference="59" description="bandwidth of the identifier's regressor filter lambda^2/(s + lambda)^2" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="20" min="0" max="200"/>
    <Float64 name="identificationMemory" valueReference="60" description="forgetting time constant of the stiffness identifier (recursive least squares)" causality="parameter" variability="fixed" initial="exact" unit="s" start="2" min="0"/>
    <Float64 name="startupTime" valueReference="61" description="the reference starts at the measured link angle and blends into qd along a smooth step over this time (0 = start on qd)" causality="parameter" variability="fixed" initial="exact" unit="s" start="1" min="0"/>
    <Boolean name="useTachometers" valueReference="2004" description="fuse the measured velocities x[2], x[4] into the observers with tachometerNoise (default: not trusted, velocities from the encoders)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="identifyStiffness" valueReference="2005" description="identify the joint stiffness online from the motor side (with adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="kEstimate" valueReference="62" description="identified joint stiffness (khat until identified; khat with estimators 1, 2)" causality="output" variability="continuous" initial="calculated" unit="N.m/rad"/>
    <Float64 name="IMin" valueReference="63" description="lower physical bound of the link inertia: the identified IEstimate stays in [IMin, IMax]" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.015" min="0"/>
    <Float64 name="IMax" valueReference="64" description="upper physical bound of the link inertia" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.06" min="0"/>
    <Float64 name="JMin" valueReference="65" description="lower physical bound of the rotor inertia: the identified JEstimate stays in [JMin, JMax]" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.002" min="0"/>
    <Float64 name="JMax" valueReference="66" description="upper physical bound of the rotor inertia" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.008" min="0"/>
    <Float64 name="IEstimate" valueReference="67" description="identified link inertia (Ihat until identified, and with estimators 1, 2 or identifyInertias false)" causality="output" variability="continuous" initial="calculated" unit="kg.m2"/>
    <Float64 name="JEstimate" valueReference="68" description="identified rotor inertia (Jhat until identified, and with estimators 1, 2 or identifyInertias false)" causality="output" variability="continuous" initial="calculated" unit="kg.m2"/>
    <Boolean name="identifyInertias" valueReference="2006" description="identify the link and rotor inertias online in the band of the spring mode (with identifyStiffness, adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="tauCoulombMax" valueReference="69" description="upper physical bound of the motor's Coulomb friction: the identified tauCoulombEstimate stays in [0, tauCoulombMax]" causality="parameter" variability="fixed" initial="exact" unit="N.m" start="0.2" min="0"/>
    <Float64 name="coulombVelocityHat" valueReference="70" description="velocity scale of the controller's Coulomb model tauCoulombEstimate tanh(motor velocity / coulombVelocityHat)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.01" min="0"/>
    <Float64 name="tauCoulombEstimate" valueReference="71" description="identified Coulomb friction of the motor, compensated in the torque (0 until identified, and with estimators 1, 2, identifyFriction false or adaptive false)" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Boolean name="identifyFriction" valueReference="2007" description="identify the motor's Coulomb friction with the stiffness and compensate it (with identifyStiffness, adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="standstillBand" valueReference="72" description="below this distance of the reference from rest at the hanging position (abs(qd) + abs(qd_d1)*1 s + abs(qd_d2)*1 s2, or the same of the reference model, whichever is larger) the fast link-side lumped terms fade linearly out of the torque, leaving their slow part: at rest there they carry only the encoders' rounding, which otherwise keeps the arm in a cycle of one to two counts (0 = never)" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0.005" min="0"/>
    <Float64 name="lumpedWeight" valueReference="73" description="weight of the fast link-side lumped terms in the torque: 1 while the reference moves or rests away from the hanging position, 0 at rest there (always 1 with estimators 1, 2 or standstillBand 0)" causality="output" variability="continuous" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <Output valueReference="15" dependencies=""/>
    <Output valueReference="16" dependencies=""/>
    <Output valueReference="28" dependencies=""/>
    <Output valueReference="48" dependencies=""/>
    <Output valueReference="52" dependencies=""/>
    <Output valueReference="62" dependencies=""/>
    <Output valueReference="67" dependencies=""/>
    <Output valueReference="68" dependencies=""/>
    <Output valueReference="71" dependencies=""/>
    <Output valueReference="73" dependencies=""/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="48"/>
    <InitialUnknown valueReference="52"/>
    <InitialUnknown valueReference="62"/>
    <InitialUnknown valueReference="67"/>
    <InitialUnknown valueReference="68"/>
    <InitialUnknown valueReference="71"/>
    <InitialUnknown valueReference="73"/>
  </ModelStructure>
</fmiModelDescription>
