<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FlexibleJointMrac" instantiationToken="{83356439-6fb8-7f0e-ad12-1ece5310ba92}" description="Closed loop: flexible-joint arm + adaptive TS-fuzzy MRAC + trajectory generator; the controller runs at controlPeriod whatever the communication step" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="FlexibleJointMrac" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="FuzzyModel">
      <Item name="EFM" value="1" description="exact sector model, 2 rules (sin x1 = (mu1 + mu2 alpha) x1 on |x1| &lt;= Omega)"/>
      <Item name="LFM" value="2" description="linearization model, 3 rules at x1 = -pi, 0, pi"/>
    </EnumerationType>
    <EnumerationType name="Trajectory">
      <Item name="regulation" value="1" description="qd = 0: regulate the link to 0 from the initial state"/>
      <Item name="sine" value="2" description="qd = qdAmp sin(qdFreq t)"/>
      <Item name="smoothStep" value="3" description="C4-smooth rise from 0 to qdAmp over qdRiseTime, then hold"/>
    </EnumerationType>
    <EnumerationType name="Estimator">
      <Item name="ESO" value="1" description="extended-state observer fed by the measured link angle (robust to sensor noise)"/>
      <Item name="differences" value="2" description="backward differences of the measured link velocity (exact sensors only)"/>
      <Item name="encoders" value="3" description="observers on both sides of the joint fed by both encoders (and the tachometers when useTachometers), stiffness identified online, lumped terms compensated"/>
    </EnumerationType>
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
  <DefaultExperiment startTime="0" stopTime="30" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="3000" description="simulation time" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="0" description="[1] link angle q1 (rad); [2] link velocity (rad/s); [3] motor angle q2 (rad); [4] motor velocity (rad/s)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="M" valueReference="4" description="current link mass M(t)" causality="output" variability="continuous" initial="calculated" unit="kg"/>
    <Float64 name="u" valueReference="5" description="motor torque to apply over the step that follows the sample" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="xm" valueReference="6" description="[1] reference-model link angle (rad); [2] reference-model link velocity (rad/s); [3] reference-model link acceleration (rad/s2); [4] reference-model link jerk (rad/s3)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="e1" valueReference="10" description="tracking error x1 - xm1 at the last sample" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="V" valueReference="11" description="tracking part e'Pe of the Lyapunov function at the last sample" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="K" valueReference="12" description="[j,i]: feedback gain of rule j on link-side coordinate zi (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="3"/>
      <Dimension start="4"/>
    </Float64>
    <Float64 name="Lg" valueReference="24" description="[i]: feed-forward gain of rule i on r" causality="output" variability="continuous" initial="calculated">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="qd" valueReference="27" description="desired link angle" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="I" valueReference="28" description="link inertia about the joint axis" causality="parameter" variability="tunable" initial="exact" unit="kg.m2" start="0.03" min="0"/>
    <Float64 name="J" valueReference="29" description="rotor inertia" causality="parameter" variability="tunable" initial="exact" unit="kg.m2" start="0.004" min="0"/>
    <Float64 name="L" valueReference="30" description="distance from the joint axis to the link centre of mass" causality="parameter" variability="tunable" initial="exact" unit="m" start="1" min="0"/>
    <Float64 name="g" valueReference="31" description="gravitational acceleration" causality="parameter" variability="tunable" initial="exact" unit="m/s2" start="9.8"/>
    <Float64 name="k" valueReference="32" description="true joint stiffness" causality="parameter" variability="tunable" initial="exact" unit="N.m/rad" start="31" min="0"/>
    <Float64 name="M0" valueReference="33" description="mean link mass" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0.2687" min="0"/>
    <Float64 name="Mamp" valueReference="34" description="amplitude of the link-mass variation M(t) = M0 + Mamp sin(Mfreq t)" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0.15"/>
    <Float64 name="Mfreq" valueReference="35" description="angular frequency of the link-mass variation" causality="parameter" variability="tunable" initial="exact" unit="rad/s" start="9.42477796076938"/>
    <Float64 name="x0" valueReference="36" description="[1] initial link angle (rad); [2] initial link velocity (rad/s); [3] initial motor angle (default: the spring holds gravity at x0[1] = pi/6) (rad); [4] initial motor velocity (rad/s)" causality="parameter" variability="fixed" initial="exact" start="0.5235987755982988 0 0.5660707110821698 0">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="maxInternalStep" valueReference="40" description="longest RK4 step; each communication step is split into equal steps no longer than this" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001" min="0"/>
    <Enumeration name="fuzzyModel" valueReference="1000" description="TS rule base: 1 = EFM (exact sector, 2 rules), 2 = LFM (linearization, 3 rules)" causality="parameter" variability="fixed" initial="exact" declaredType="FuzzyModel" start="1"/>
    <Boolean name="adaptive" valueReference="2000" description="adapt the PDC gains online; false = fixed nominal-gain PDC baseline" causality="parameter" variability="tunable" initial="exact" start="true"/>
    <Float64 name="omega0" valueReference="41" description="reference-model speed: characteristic polynomial s^4 + 5w s^3 + 10w^2 s^2 + 10w^3 s + 4w^4 (w = 1 is the paper's Eq. 39)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="40" min="0" max="80"/>
    <Float64 name="gammaBar" valueReference="42" description="normalised adaptation gain; the law uses gamma = gammaBar omega0^5 / bhat" causality="parameter" variability="tunable" initial="exact" start="300" min="0"/>
    <Float64 name="sigma" valueReference="43" description="sigma-modification rate pulling the gains toward their initial values" causality="parameter" variability="tunable" initial="exact" unit="1/s" start="0.1" min="0"/>
    <Boolean name="normalized" valueReference="2001" description="divide the adaptive law by 1 + z'Gphi z + gr r^2 (normalised gradient)" causality="parameter" variability="tunable" initial="exact" start="true"/>
    <Float64 name="Q1" valueReference="44" description="[1] Q1 diagonal entry 1 of the Lyapunov equation A1'P1 + P1A1 = -Q1 (omega0 = 1 model); [2] Q1 diagonal entry 2; [3] Q1 diagonal entry 3; [4] Q1 diagonal entry 4" causality="parameter" variability="fixed" initial="exact" start="1 1 1 1" min="0">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="Ihat" valueReference="48" description="nominal link inertia for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.03" min="0"/>
    <Float64 name="Jhat" valueReference="49" description="nominal rotor inertia for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.004" min="0"/>
    <Float64 name="Lhat" valueReference="50" description="nominal centre-of-mass distance for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="m" start="1" min="0"/>
    <Float64 name="ghat" valueReference="51" description="nominal gravity for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="m/s2" start="9.8" min="0"/>
    <Float64 name="Mhat" valueReference="52" description="nominal link mass for the initial gains" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.2687" min="0"/>
    <Float64 name="khat" valueReference="53" description="nominal joint stiffness for the initial gains (the paper's k(0) = 28)" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="28" min="0"/>
    <Float64 name="Omega" valueReference="54" description="EFM sector half-width: alpha = sin(Omega)/Omega, must lie in (0, pi)" causality="parameter" variability="fixed" initial="exact" unit="rad" start="2.85" min="0" max="3.141592653589793"/>
    <Float64 name="uMax" valueReference="55" description="torque limit: u is clamped to [-uMax, uMax]" causality="parameter" variability="tunable" initial="exact" unit="N.m" start="10" min="0"/>
    <Boolean name="referenceFromPlant" valueReference="2002" description="start the reference model at the measured [x1, x2, 0, 0] instead of at [qd, qd_d1, qd_d2, qd_d3], so e(0) = 0 and the reference model itself carries the arm to qd" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Enumeration name="trajectory" valueReference="1001" description="desired trajectory: 1 = regulation to 0, 2 = sine, 3 = smooth step" causality="parameter" variability="fixed" initial="exact" declaredType="Trajectory" start="2"/>
    <Float64 name="qdAmp" valueReference="56" description="amplitude of the sine, or height of the smooth step" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0.5"/>
    <Float64 name="qdFreq" valueReference="57" description="angular frequency of the sine" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="1"/>
    <Float64 name="qdRiseTime" valueReference="58" description="duration of the smooth step's rise" causality="parameter" variability="fixed" initial="exact" unit="s" start="2" min="0"/>
    <Float64 name="controlPeriod" valueReference="59" description="fixed sample period of the internal controller, whatever the communication step" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001" min="0" max="0.002"/>
    <Enumeration name="estimator" valueReference="1002" description="source of the link acceleration and jerk: 1 = extended-state observer on the measured link angle, 2 = backward differences of the measured link velocity, 3 = observers on both encoders with the stiffness identified online (default)" causality="parameter" variability="fixed" initial="exact" declaredType="Estimator" start="3"/>
    <Float64 name="esoBandwidth" valueReference="60" description="ESO bandwidth: its error poles sit near this value (faster tracks the disturbance better and passes more encoder noise)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="150" min="0" max="600"/>
    <Float64 name="esoStiffness" valueReference="61" description="upper bound of the true joint stiffness; the ESO input gain is esoStiffness/(Ihat Jhat) and must not underestimate the true one" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="40" min="0"/>
    <Boolean name="disturbanceCompensation" valueReference="2003" description="subtract the ESO's lumped-disturbance estimate fHat/b0 from the torque" causality="parameter" variability="tunable" initial="exact" start="false"/>
    <Float64 name="zHat" valueReference="62" description="[1] link angle used by the law (the measured one) (rad); [2] estimated link velocity (rad/s); [3] estimated link acceleration (rad/s2); [4] estimated link jerk (rad/s3)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="fHat" valueReference="66" description="ESO estimate of the lumped disturbance in the link jerk's derivative (0 with differences)" causality="output" variability="continuous" initial="calculated" unit="rad/s4"/>
    <Int32 name="linkEncoderCounts" valueReference="1003" description="link encoder counts per revolution: the measured link angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact" start="0" min="0"/>
    <Int32 name="motorEncoderCounts" valueReference="1004" description="motor encoder counts per revolution: the measured motor angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact" start="0" min="0"/>
    <Enumeration name="velocitySensor" valueReference="1005" description="measured velocities: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles" causality="parameter" variability="fixed" initial="exact" declaredType="VelocitySensor" start="1"/>
    <Int32 name="noiseSeed" valueReference="1006" description="seed of the sensor-noise generator (same seed, same noise)" causality="parameter" variability="fixed" initial="exact" start="1" min="0"/>
    <Float64 name="velocityNoise" valueReference="67" description="standard deviation of the tachometer noise on both velocities, per sample" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0" min="0"/>
    <Float64 name="y" valueReference="68" description="[1] measured link angle (rad); [2] measured link velocity (rad/s); [3] measured motor angle (rad); [4] measured motor velocity (rad/s)" causality="output" variability="continuous" initial="calculated">
      <Dimension start="4"/>
    </Float64>
    <Float64 name="lateFrom" valueReference="72" description="start of the late window of rmsErrorLate" causality="parameter" variability="fixed" initial="exact" unit="s" start="5" min="0"/>
    <Float64 name="rmsError" valueReference="73" description="RMS of x[1] - qd over the controller samples t0, t0 + controlPeriod, ... the plant has reached" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="rmsErrorLate" valueReference="74" description="RMS of x[1] - qd over the controller samples at or after lateFrom (0 before the first)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="maxAbsError" valueReference="75" description="max abs(x[1] - qd) over the controller samples" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="peakTorque" valueReference="76" description="max abs(u) over the initial torque and the torque of every controller sample" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="torqueChangeStd" valueReference="77" description="population standard deviation of the per-sample torque change u(t_n) - u(t_n-1), from the initial torque on (0 before the first sample)" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="bLink" valueReference="78" description="viscous friction on the link: torque -bLink x2" causality="parameter" variability="tunable" initial="exact" unit="N.m.s/rad" start="0" min="0"/>
    <Float64 name="bMotor" valueReference="79" description="viscous friction on the motor: torque -bMotor x4" causality="parameter" variability="tunable" initial="exact" unit="N.m.s/rad" start="0" min="0"/>
    <Float64 name="tauCoulomb" valueReference="80" description="Coulomb friction on the motor, smooth: torque -tauCoulomb tanh(x4 / coulombVelocity)" causality="parameter" variability="tunable" initial="exact" unit="N.m" start="0" min="0"/>
    <Float64 name="coulombVelocity" valueReference="81" description="velocity scale of the smooth Coulomb friction (the tanh reaches 76 % of tauCoulomb at this speed)" causality="parameter" variability="tunable" initial="exact" unit="rad/s" start="0.01" min="0"/>
    <Float64 name="observerBandwidth" valueReference="82" description="bandwidth of the two joint-side observers of estimator 3: faster follows the lumped terms better and passes more encoder noise into the torque" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="105" min="0" max="600"/>
    <Float64 name="tachometerNoise" valueReference="83" description="standard deviation of the tachometer noise per sample, used when useTachometers (0 = exact)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.01" min="0"/>
    <Float64 name="angleNoise" valueReference="84" description="standard deviation of the angle measurements (2.77e-5 rad: the quantisation of a 16-bit encoder); only its ratio to tachometerNoise matters" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0.0000277" min="0"/>
    <Float64 name="kMin" valueReference="85" description="lower physical bound of the joint stiffness: the identified kEstimate stays in [kMin, kMax]" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="5" min="0"/>
    <Float64 name="kMax" valueReference="86" description="upper physical bound of the joint stiffness" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="120" min="0"/>
    <Float64 name="identificationBandwidth" valueReference="87" description="bandwidth of the identifier's regressor filter lambda^2/(s + lambda)^2" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="20" min="0" max="200"/>
    <Float64 name="identificationMemory" valueReference="88" description="forgetting time constant of the stiffness identifier (recursive least squares)" causality="parameter" variability="fixed" initial="exact" unit="s" start="2" min="0"/>
    <Float64 name="startupTime" valueReference="89" description="the reference starts at the measured link angle and blends into qd along a smooth step over this time (0 = start on qd)" causality="parameter" variability="fixed" initial="exact" unit="s" start="1" min="0"/>
    <Boolean name="useTachometers" valueReference="2004" description="fuse the measured velocities x[2], x[4] into the observers with tachometerNoise (default: not trusted, velocities from the encoders)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="identifyStiffness" valueReference="2005" description="identify the joint stiffness online from the motor side (with adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="kEstimate" valueReference="90" description="identified joint stiffness (khat until identified; khat with estimators 1, 2)" causality="output" variability="continuous" initial="calculated" unit="N.m/rad"/>
    <Float64 name="IMin" valueReference="91" description="lower physical bound of the link inertia: the identified IEstimate stays in [IMin, IMax]" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.015" min="0"/>
    <Float64 name="IMax" valueReference="92" description="upper physical bound of the link inertia" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.06" min="0"/>
    <Float64 name="JMin" valueReference="93" description="lower physical bound of the rotor inertia: the identified JEstimate stays in [JMin, JMax]" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.002" min="0"/>
    <Float64 name="JMax" valueReference="94" description="upper physical bound of the rotor inertia" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.008" min="0"/>
    <Float64 name="IEstimate" valueReference="95" description="identified link inertia (Ihat until identified, and with estimators 1, 2 or identifyInertias false)" causality="output" variability="continuous" initial="calculated" unit="kg.m2"/>
    <Float64 name="JEstimate" valueReference="96" description="identified rotor inertia (Jhat until identified, and with estimators 1, 2 or identifyInertias false)" causality="output" variability="continuous" initial="calculated" unit="kg.m2"/>
    <Boolean name="identifyInertias" valueReference="2006" description="identify the link and rotor inertias online in the band of the spring mode (with identifyStiffness, adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="tauCoulombMax" valueReference="97" description="upper physical bound of the motor's Coulomb friction: the identified tauCoulombEstimate stays in [0, tauCoulombMax]" causality="parameter" variability="fixed" initial="exact" unit="N.m" start="0.2" min="0"/>
    <Float64 name="coulombVelocityHat" valueReference="98" description="velocity scale of the controller's Coulomb model tauCoulombEstimate tanh(motor velocity / coulombVelocityHat)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.01" min="0"/>
    <Float64 name="tauCoulombEstimate" valueReference="99" description="identified Coulomb friction of the motor, compensated in the torque (0 until identified, and with estimators 1, 2, identifyFriction false or adaptive false)" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Boolean name="identifyFriction" valueReference="2007" description="identify the motor's Coulomb friction with the stiffness and compensate it (with identifyStiffness, adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="standstillBand" valueReference="100" description="below this distance of the reference from rest at the hanging position (abs(qd) + abs(qd_d1)*1 s + abs(qd_d2)*1 s2, or the same of the reference model, whichever is larger) the fast link-side lumped terms fade linearly out of the torque, leaving their slow part: at rest there they carry only the encoders' rounding, which otherwise keeps the arm in a cycle of one to two counts (0 = never)" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0.005" min="0"/>
    <Float64 name="lumpedWeight" valueReference="101" description="weight of the fast link-side lumped terms in the torque: 1 while the reference moves or rests away from the hanging position, 0 at rest there (always 1 with estimators 1, 2 or standstillBand 0)" causality="output" variability="continuous" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="24" dependencies=""/>
    <Output valueReference="27" dependencies=""/>
    <Output valueReference="62" dependencies=""/>
    <Output valueReference="66" dependencies=""/>
    <Output valueReference="68" dependencies=""/>
    <Output valueReference="73" dependencies=""/>
    <Output valueReference="74" dependencies=""/>
    <Output valueReference="75" dependencies=""/>
    <Output valueReference="76" dependencies=""/>
    <Output valueReference="77" dependencies=""/>
    <Output valueReference="90" dependencies=""/>
    <Output valueReference="95" dependencies=""/>
    <Output valueReference="96" dependencies=""/>
    <Output valueReference="99" dependencies=""/>
    <Output valueReference="101" dependencies=""/>
    <InitialUnknown valueReference="0"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="62"/>
    <InitialUnknown valueReference="66"/>
    <InitialUnknown valueReference="68"/>
    <InitialUnknown valueReference="73"/>
    <InitialUnknown valueReference="74"/>
    <InitialUnknown valueReference="75"/>
    <InitialUnknown valueReference="76"/>
    <InitialUnknown valueReference="77"/>
    <InitialUnknown valueReference="90"/>
    <InitialUnknown valueReference="95"/>
    <InitialUnknown valueReference="96"/>
    <InitialUnknown valueReference="99"/>
    <InitialUnknown valueReference="101"/>
  </ModelStructure>
</fmiModelDescription>
