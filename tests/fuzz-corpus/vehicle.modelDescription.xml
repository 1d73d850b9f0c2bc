<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hevesim.Vehicle" guid="{ea32babd-6f23-533e-b25e-95aaa0838c4e}" description="Enhanced point mass of the International 4700 (paper Table 3): longitudinal body and driven wheels coupled to rear heave through the tyre's normal load, load transfer to the driven axle, tyre force from slip saturating at mu, aero drag, rolling resistance, grade, friction brake" version="0.1.0" generationTool="hevesim fmi-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hevesim_vehicle" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="%" factor="100"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
      <DisplayUnit name="kWh" factor="2.7777777777777776e-7"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
      <DisplayUnit name="kW" factor="0.001"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="g" factor="1000"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mi" factor="0.0006213711922373339"/>
      <DisplayUnit name="km" factor="0.001"/>
    </Unit>
    <Unit name="m/N">
      <BaseUnit kg="-1" s="2"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mph" factor="2.2369362920544025"/>
      <DisplayUnit name="km/h" factor="3.6"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events: mode changes, limit activations, shifts"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard (enabled even when logging is off)"/>
    <Category name="logStatusError" description="Calls that return fmi2Error (enabled even when logging is off)"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal (enabled even when logging is off)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1369" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="axle_torque" valueReference="0" description="Driveshaft torque on the driven wheels [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="brake_torque" valueReference="1" description="Friction brake torque asked for at the wheels, &gt;= 0; acts against rotation [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="grade" valueReference="2" description="Road grade angle, positive uphill [rad]" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="speed" valueReference="3" description="Vehicle speed [m/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mph"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_speed" valueReference="4" description="Driven-wheel speed [rad/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="distance" valueReference="5" description="Distance travelled since the start [m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mi"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration" valueReference="6" description="Longitudinal acceleration [m/s2]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="heave" valueReference="7" description="Rear sprung-mass height above its static position [m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="axle_heave" valueReference="8" description="Rear axle height above its static position [m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="tire_slip" valueReference="9" description="Longitudinal slip of the driven tyres (w*r - v)/max(|v|, |w*r|, 0.5 m/s) [1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="tire_force" valueReference="10" description="Longitudinal force of the driven tyres on the road [N]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="normal_load" valueReference="11" description="Normal load on the driven tyres [N]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="applied_brake_torque" valueReference="12" description="Friction brake torque acting on the wheels [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="axle_power" valueReference="13" description="Power into the wheels from the driveshafts [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="tractive_power" valueReference="14" description="Tyre force times vehicle speed [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="aero_power" valueReference="15" description="Power against aerodynamic drag [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="rolling_power" valueReference="16" description="Power against rolling resistance [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="grade_power" valueReference="17" description="Power against grade (negative downhill) [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="brake_power" valueReference="18" description="Power dissipated by the friction brakes [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="bearing_power" valueReference="19" description="Power dissipated in the wheel bearings [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="slip_power" valueReference="20" description="Power dissipated in tyre slip [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="heave_damping_power" valueReference="21" description="Power dissipated in suspension and tyre dampers [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="kinetic_energy" valueReference="22" description="Kinetic energy of body and driven wheels [J]" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="initial_speed" valueReference="23" description="Speed at the start time [m/s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mph" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="sprung_mass" valueReference="24" description="Sprung mass (paper: 6581.6) [kg]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" start="6581.6"/>
    </ScalarVariable>
    <ScalarVariable name="unsprung_mass_rear" valueReference="25" description="Rear unsprung mass (paper: 430.9) [kg]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" start="430.9"/>
    </ScalarVariable>
    <ScalarVariable name="unsprung_mass_front" valueReference="26" description="Front unsprung mass (paper: 244.9) [kg]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" start="244.9"/>
    </ScalarVariable>
    <ScalarVariable name="cg_from_front" valueReference="27" description="CG location from the front axle as a fraction of the wheelbase (paper: 0.61875) [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.61875"/>
    </ScalarVariable>
    <ScalarVariable name="cg_height_over_wheelbase" valueReference="28" description="CG height over wheelbase, for load transfer [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_inertia" valueReference="29" description="Driven wheels and tyres (paper: 18.755) [kg.m2]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.001" start="18.755"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_radius" valueReference="30" description="Rolling radius (paper: 0.4131) [m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" start="0.4131"/>
    </ScalarVariable>
    <ScalarVariable name="bearing_damping" valueReference="31" description="Wheel bearing damping (paper: 3.0) [N.m.s/rad]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="friction_coefficient" valueReference="32" description="Road/tyre friction coefficient (paper: 0.7) [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="slip_stiffness" valueReference="33" description="Longitudinal slip stiffness per unit normal load [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="aero_coefficient" valueReference="34" description="Aerodynamic drag 0.5*rho*Cd*A (paper: 2.081) [kg/m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m" min="0" start="2.081"/>
    </ScalarVariable>
    <ScalarVariable name="rolling_resistance" valueReference="35" description="Rolling resistance coefficient [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="0.00938"/>
    </ScalarVariable>
    <ScalarVariable name="suspension_compliance" valueReference="36" description="Rear suspension compliance (paper: 6.34461e-7) [m/N]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/N" min="1e-12" start="6.34461e-7"/>
    </ScalarVariable>
    <ScalarVariable name="suspension_damping" valueReference="37" description="Rear suspension damping (paper: 7000) [N.s/m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" start="7000"/>
    </ScalarVariable>
    <ScalarVariable name="tire_compliance" valueReference="38" description="Rear tyre compliance (paper: 2.97403e-7) [m/N]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/N" min="1e-12" start="2.97403e-7"/>
    </ScalarVariable>
    <ScalarVariable name="tire_damping" valueReference="39" description="Rear tyre damping (paper: 2000) [N.s/m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" start="2000"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="5" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="6" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="7" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="8" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="9" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="10" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="11" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="12" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="13" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="14" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="15" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="16" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="17" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="18" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="19" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="20" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="21" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="22" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
      <Unknown index="23" dependencies="1 2 3 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
