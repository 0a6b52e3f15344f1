<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FlexibleJointMrac" guid="{83356439-6fb8-7f0e-ad12-1ece5310ba92}" description="Closed loop: flexible-joint arm + adaptive TS-fuzzy MRAC + trajectory generator; the controller runs at controlPeriod whatever the communication step" author="tsfuzzy_fmu maintainers" version="0.1.0" license="MIT" generationTool="tsfuzzy_fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FlexibleJointMrac" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <SimpleType name="FuzzyModel">
      <Enumeration>
        <Item name="EFM" value="1" description="exact sector model, 2 rules (sin x1 = (mu1 + mu2 alpha) x1 on |x1| &lt;= Omega)"/>
        <Item name="LFM" value="2" description="linearization model, 3 rules at x1 = -pi, 0, pi"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Trajectory">
      <Enumeration>
        <Item name="regulation" value="1" description="qd = 0: regulate the link to 0 from the initial state"/>
        <Item name="sine" value="2" description="qd = qdAmp sin(qdFreq t)"/>
        <Item name="smoothStep" value="3" description="C4-smooth rise from 0 to qdAmp over qdRiseTime, then hold"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Estimator">
      <Enumeration>
        <Item name="ESO" value="1" description="extended-state observer fed by the measured link angle (robust to sensor noise)"/>
        <Item name="differences" value="2" description="backward differences of the measured link velocity (exact sensors only)"/>
        <Item name="encoders" value="3" description="observers on both sides of the joint fed by both encoders (and the tachometers when useTachometers), stiffness identified online, lumped terms compensated"/>
      </Enumeration>
    </SimpleType>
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
  <DefaultExperiment startTime="0" stopTime="30" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="x[1]" valueReference="0" description="link angle q1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="x[2]" valueReference="1" description="link velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="x[3]" valueReference="2" description="motor angle q2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="x[4]" valueReference="3" description="motor velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="M" valueReference="4" description="current link mass M(t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="5" description="motor torque to apply over the step that follows the sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="xm[1]" valueReference="6" description="reference-model link angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="xm[2]" valueReference="7" description="reference-model link velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="xm[3]" valueReference="8" description="reference-model link acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="xm[4]" valueReference="9" description="reference-model link jerk" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s3"/>
    </ScalarVariable>
    <ScalarVariable name="e1" valueReference="10" description="tracking error x1 - xm1 at the last sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="V" valueReference="11" description="tracking part e'Pe of the Lyapunov function at the last sample" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[1,1]" valueReference="12" description="feedback gain of rule 1 on link-side coordinate z1 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[1,2]" valueReference="13" description="feedback gain of rule 1 on link-side coordinate z2 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[1,3]" valueReference="14" description="feedback gain of rule 1 on link-side coordinate z3 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[1,4]" valueReference="15" description="feedback gain of rule 1 on link-side coordinate z4 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[2,1]" valueReference="16" description="feedback gain of rule 2 on link-side coordinate z1 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[2,2]" valueReference="17" description="feedback gain of rule 2 on link-side coordinate z2 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[2,3]" valueReference="18" description="feedback gain of rule 2 on link-side coordinate z3 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[2,4]" valueReference="19" description="feedback gain of rule 2 on link-side coordinate z4 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[3,1]" valueReference="20" description="feedback gain of rule 3 on link-side coordinate z1 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[3,2]" valueReference="21" description="feedback gain of rule 3 on link-side coordinate z2 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[3,3]" valueReference="22" description="feedback gain of rule 3 on link-side coordinate z3 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="K[3,4]" valueReference="23" description="feedback gain of rule 3 on link-side coordinate z4 (u = -sum m_j K_j z + ...)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="Lg[1]" valueReference="24" description="feed-forward gain of rule 1 on r" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="Lg[2]" valueReference="25" description="feed-forward gain of rule 2 on r" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="Lg[3]" valueReference="26" description="feed-forward gain of rule 3 on r" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="qd" valueReference="27" description="desired link angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="I" valueReference="28" description="link inertia about the joint axis" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="0.03" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="J" valueReference="29" description="rotor inertia" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="0.004" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="30" description="distance from the joint axis to the link centre of mass" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="31" description="gravitational acceleration" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" start="9.8"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="32" description="true joint stiffness" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="31" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="M0" valueReference="33" description="mean link mass" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0.2687" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Mamp" valueReference="34" description="amplitude of the link-mass variation M(t) = M0 + Mamp sin(Mfreq t)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="Mfreq" valueReference="35" description="angular frequency of the link-mass variation" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" start="9.42477796076938"/>
    </ScalarVariable>
    <ScalarVariable name="x0[1]" valueReference="36" description="initial link angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.5235987755982988"/>
    </ScalarVariable>
    <ScalarVariable name="x0[2]" valueReference="37" description="initial link velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x0[3]" valueReference="38" description="initial motor angle (default: the spring holds gravity at x0[1] = pi/6)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.5660707110821698"/>
    </ScalarVariable>
    <ScalarVariable name="x0[4]" valueReference="39" description="initial motor velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="maxInternalStep" valueReference="40" description="longest RK4 step; each communication step is split into equal steps no longer than this" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="fuzzyModel" valueReference="0" description="TS rule base: 1 = EFM (exact sector, 2 rules), 2 = LFM (linearization, 3 rules)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="FuzzyModel" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="adaptive" valueReference="0" description="adapt the PDC gains online; false = fixed nominal-gain PDC baseline" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="omega0" valueReference="41" description="reference-model speed: characteristic polynomial s^4 + 5w s^3 + 10w^2 s^2 + 10w^3 s + 4w^4 (w = 1 is the paper's Eq. 39)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="40" min="0" max="80"/>
    </ScalarVariable>
    <ScalarVariable name="gammaBar" valueReference="42" description="normalised adaptation gain; the law uses gamma = gammaBar omega0^5 / bhat" causality="parameter" variability="tunable" initial="exact">
      <Real start="300" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="sigma" valueReference="43" description="sigma-modification rate pulling the gains toward their initial values" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" start="0.1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="normalized" valueReference="1" description="divide the adaptive law by 1 + z'Gphi z + gr r^2 (normalised gradient)" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="Q1[1]" valueReference="44" description="Q1 diagonal entry 1 of the Lyapunov equation A1'P1 + P1A1 = -Q1 (omega0 = 1 model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Q1[2]" valueReference="45" description="Q1 diagonal entry 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Q1[3]" valueReference="46" description="Q1 diagonal entry 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Q1[4]" valueReference="47" description="Q1 diagonal entry 4" causality="parameter" variability="fixed" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Ihat" valueReference="48" description="nominal link inertia for the initial gains" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.03" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Jhat" valueReference="49" description="nominal rotor inertia for the initial gains" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.004" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Lhat" valueReference="50" description="nominal centre-of-mass distance for the initial gains" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="ghat" valueReference="51" description="nominal gravity for the initial gains" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.8" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Mhat" valueReference="52" description="nominal link mass for the initial gains" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.2687" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="khat" valueReference="53" description="nominal joint stiffness for the initial gains (the paper's k(0) = 28)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="28" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega" valueReference="54" description="EFM sector half-width: alpha = sin(Omega)/Omega, must lie in (0, pi)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="2.85" min="0" max="3.141592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="uMax" valueReference="55" description="torque limit: u is clamped to [-uMax, uMax]" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" start="10" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="referenceFromPlant" valueReference="2" description="start the reference model at the measured [x1, x2, 0, 0] instead of at [qd, qd_d1, qd_d2, qd_d3], so e(0) = 0 and the reference model itself carries the arm to qd" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="trajectory" valueReference="1" description="desired trajectory: 1 = regulation to 0, 2 = sine, 3 = smooth step" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Trajectory" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="qdAmp" valueReference="56" description="amplitude of the sine, or height of the smooth step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="qdFreq" valueReference="57" description="angular frequency of the sine" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="qdRiseTime" valueReference="58" description="duration of the smooth step's rise" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="controlPeriod" valueReference="59" description="fixed sample period of the internal controller, whatever the communication step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001" min="0" max="0.002"/>
    </ScalarVariable>
    <ScalarVariable name="estimator" valueReference="2" description="source of the link acceleration and jerk: 1 = extended-state observer on the measured link angle, 2 = backward differences of the measured link velocity, 3 = observers on both encoders with the stiffness identified online (default)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Estimator" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="esoBandwidth" valueReference="60" description="ESO bandwidth: its error poles sit near this value (faster tracks the disturbance better and passes more encoder noise)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="150" min="0" max="600"/>
    </ScalarVariable>
    <ScalarVariable name="esoStiffness" valueReference="61" description="upper bound of the true joint stiffness; the ESO input gain is esoStiffness/(Ihat Jhat) and must not underestimate the true one" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="40" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="disturbanceCompensation" valueReference="3" description="subtract the ESO's lumped-disturbance estimate fHat/b0 from the torque" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="zHat[1]" valueReference="62" description="link angle used by the law (the measured one)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="zHat[2]" valueReference="63" description="estimated link velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="zHat[3]" valueReference="64" description="estimated link acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="zHat[4]" valueReference="65" description="estimated link jerk" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s3"/>
    </ScalarVariable>
    <ScalarVariable name="fHat" valueReference="66" description="ESO estimate of the lumped disturbance in the link jerk's derivative (0 with differences)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s4"/>
    </ScalarVariable>
    <ScalarVariable name="linkEncoderCounts" valueReference="3" description="link encoder counts per revolution: the measured link angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="motorEncoderCounts" valueReference="4" description="motor encoder counts per revolution: the measured motor angle is rounded to 2 pi / counts (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="velocitySensor" valueReference="5" description="measured velocities: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="VelocitySensor" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="noiseSeed" valueReference="6" description="seed of the sensor-noise generator (same seed, same noise)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="velocityNoise" valueReference="67" description="standard deviation of the tachometer noise on both velocities, per sample" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="y[1]" valueReference="68" description="measured link angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="y[2]" valueReference="69" description="measured link velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="y[3]" valueReference="70" description="measured motor angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="y[4]" valueReference="71" description="measured motor velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="lateFrom" valueReference="72" description="start of the late window of rmsErrorLate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="5" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="rmsError" valueReference="73" description="RMS of x[1] - qd over the controller samples t0, t0 + controlPeriod, ... the plant has reached" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="rmsErrorLate" valueReference="74" description="RMS of x[1] - qd over the controller samples at or after lateFrom (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="maxAbsError" valueReference="75" description="max abs(x[1] - qd) over the controller samples" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="peakTorque" valueReference="76" description="max abs(u) over the initial torque and the torque of every controller sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="torqueChangeStd" valueReference="77" description="population standard deviation of the per-sample torque change u(t_n) - u(t_n-1), from the initial torque on (0 before the first sample)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="bLink" valueReference="78" description="viscous friction on the link: torque -bLink x2" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="bMotor" valueReference="79" description="viscous friction on the motor: torque -bMotor x4" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="tauCoulomb" valueReference="80" description="Coulomb friction on the motor, smooth: torque -tauCoulomb tanh(x4 / coulombVelocity)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="coulombVelocity" valueReference="81" description="velocity scale of the smooth Coulomb friction (the tanh reaches 76 % of tauCoulomb at this speed)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" start="0.01" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="observerBandwidth" valueReference="82" description="bandwidth of the two joint-side observers of estimator 3: faster follows the lumped terms better and passes more encoder noise into the torque" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="105" min="0" max="600"/>
    </ScalarVariable>
    <ScalarVariable name="tachometerNoise" valueReference="83" description="standard deviation of the tachometer noise per sample, used when useTachometers (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.01" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="angleNoise" valueReference="84" description="standard deviation of the angle measurements (2.77e-5 rad: the quantisation of a 16-bit encoder); only its ratio to tachometerNoise matters" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0000277" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="kMin" valueReference="85" description="lower physical bound of the joint stiffness: the identified kEstimate stays in [kMin, kMax]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="5" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="kMax" valueReference="86" description="upper physical bound of the joint stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="120" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="identificationBandwidth" valueReference="87" description="bandwidth of the identifier's regressor filter lambda^2/(s + lambda)^2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="20" min="0" max="200"/>
    </ScalarVariable>
    <ScalarVariable name="identificationMemory" valueReference="88" description="forgetting time constant of the stiffness identifier (recursive least squares)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="startupTime" valueReference="89" description="the reference starts at the measured link angle and blends into qd along a smooth step over this time (0 = start on qd)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="useTachometers" valueReference="4" description="fuse the measured velocities x[2], x[4] into the observers with tachometerNoise (default: not trusted, velocities from the encoders)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="identifyStiffness" valueReference="5" description="identify the joint stiffness online from the motor side (with adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="kEstimate" valueReference="90" description="identified joint stiffness (khat until identified; khat with estimators 1, 2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m/rad"/>
    </ScalarVariable>
    <ScalarVariable name="IMin" valueReference="91" description="lower physical bound of the link inertia: the identified IEstimate stays in [IMin, IMax]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.015" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="IMax" valueReference="92" description="upper physical bound of the link inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.06" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="JMin" valueReference="93" description="lower physical bound of the rotor inertia: the identified JEstimate stays in [JMin, JMax]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.002" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="JMax" valueReference="94" description="upper physical bound of the rotor inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.008" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="IEstimate" valueReference="95" description="identified link inertia (Ihat until identified, and with estimators 1, 2 or identifyInertias false)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <ScalarVariable name="JEstimate" valueReference="96" description="identified rotor inertia (Jhat until identified, and with estimators 1, 2 or identifyInertias false)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <ScalarVariable name="identifyInertias" valueReference="6" description="identify the link and rotor inertias online in the band of the spring mode (with identifyStiffness, adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="tauCoulombMax" valueReference="97" description="upper physical bound of the motor's Coulomb friction: the identified tauCoulombEstimate stays in [0, tauCoulombMax]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="0.2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="coulombVelocityHat" valueReference="98" description="velocity scale of the controller's Coulomb model tauCoulombEstimate tanh(motor velocity / coulombVelocityHat)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.01" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="tauCoulombEstimate" valueReference="99" description="identified Coulomb friction of the motor, compensated in the torque (0 until identified, and with estimators 1, 2, identifyFriction false or adaptive false)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="identifyFriction" valueReference="7" description="identify the motor's Coulomb friction with the stiffness and compensate it (with identifyStiffness, adaptive; estimator 3)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="standstillBand" valueReference="100" description="below this distance of the reference from rest at the hanging position (abs(qd) + abs(qd_d1)*1 s + abs(qd_d2)*1 s2, or the same of the reference model, whichever is larger) the fast link-side lumped terms fade linearly out of the torque, leaving their slow part: at rest there they carry only the encoders' rounding, which otherwise keeps the arm in a cycle of one to two counts (0 = never)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.005" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="lumpedWeight" valueReference="101" description="weight of the fast link-side lumped terms in the torque: 1 while the reference moves or rests away from the hanging position, 0 at rest there (always 1 with estimators 1, 2 or standstillBand 0)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="104" dependencies=""/>
      <Unknown index="109" dependencies=""/>
      <Unknown index="110" dependencies=""/>
      <Unknown index="114" dependencies=""/>
      <Unknown index="117" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="104"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="114"/>
      <Unknown index="117"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
