<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hevesim.Engine" guid="{0843b1cc-1b29-5855-8e2d-be8f2c9b7a7a}" description="Turbocharged DI diesel (7.3 L V8 T444E by default; 6 cylinders give the hybrid's 5.5 L V6): brake torque from (speed, fuel per cylinder per cycle) inverted from ADVISOR FC_CI163, fuel injection controller with idle and overspeed governors and smoke limiter on a lagging boost, rotational dynamics with closed-throttle friction" version="0.1.0" generationTool="hevesim fmi-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hevesim_engine" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="%" factor="100"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
      <DisplayUnit name="kWh" factor="2.7777777777777776e-7"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-5"/>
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
    <Unit name="kg.s/rad">
      <BaseUnit kg="1" s="1" rad="-1"/>
    </Unit>
    <Unit name="kg/J">
      <BaseUnit m="-2" s="2"/>
      <DisplayUnit name="g/kWh" factor="3600000000"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
      <DisplayUnit name="g/s" factor="1000"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mi" factor="0.0006213711922373339"/>
      <DisplayUnit name="km" factor="0.001"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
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
    <ScalarVariable name="torque_demand" valueReference="0" description="Brake torque demanded; the fuel controller injects the fuel for it, none at or below the closed-throttle torque (fuel cut) [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="engine_on" valueReference="1" description="Fuel enabled; false = no fuel, the engine coasts down; true below the firing speed cranks with the starter" causality="input" variability="discrete">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="load_torque" valueReference="2" description="Load on the crankshaft: torque-converter pump torque plus the transmission's charging pump [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="speed" valueReference="3" description="Crankshaft speed [rad/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="brake_torque" valueReference="4" description="Brake torque at the flywheel; negative = closed-throttle friction [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="fuel_rate" valueReference="5" description="Fuel mass flow [kg/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg/s" displayUnit="g/s"/>
    </ScalarVariable>
    <ScalarVariable name="fuel_used" valueReference="6" description="Fuel burnt since the start time [kg]" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="boost_pressure" valueReference="7" description="Intake manifold absolute pressure [Pa]" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <ScalarVariable name="bsfc" valueReference="8" description="Brake-specific fuel consumption at the operating point; 0 below 1 kW [kg/J]" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg/J" displayUnit="g/kWh"/>
    </ScalarVariable>
    <ScalarVariable name="fuel_per_cycle" valueReference="9" description="Fuel injected per cylinder per cycle [kg]" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="max_torque" valueReference="10" description="Steady full-load torque at the present speed [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="closed_throttle_torque" valueReference="11" description="Brake torque with no fuel (motoring friction) at the present speed, &lt;= 0 [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="available_torque" valueReference="12" description="Largest torque the smoke limiter and governors allow now [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="fuel_limit" valueReference="13" description="What bounds the fuel: 0 none, 1 full load, 2 smoke (boost), 3 overspeed governor, 4 idle governor, 5 off or cranking" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="starter_power" valueReference="14" description="Power the starter delivers to the crankshaft while cranking [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="brake_work" valueReference="15" description="Brake work delivered at the flywheel since the start time [J]" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="starter_work" valueReference="16" description="Work delivered by the starter since the start time [J]" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="kinetic_energy" valueReference="17" description="Kinetic energy of the engine's rotating parts [J]" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="cylinders" valueReference="18" description="Cylinders firing: 8 is the 7.3 L V8, 6 the hybrid's 5.475 L V6 [1]" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" start="8"/>
    </ScalarVariable>
    <ScalarVariable name="bore" valueReference="19" description="Cylinder bore; with stroke and cylinders gives the displacement [m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" start="0.1044"/>
    </ScalarVariable>
    <ScalarVariable name="stroke" valueReference="20" description="Piston stroke [m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" start="0.1062"/>
    </ScalarVariable>
    <ScalarVariable name="inertia" valueReference="21" description="Rotating inertia of engine, flywheel and torque-converter pump [kg.m2]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.001" start="1.809"/>
    </ScalarVariable>
    <ScalarVariable name="initial_speed" valueReference="22" description="Crankshaft speed at the start time [rad/s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="0" start="83.7758040957278"/>
    </ScalarVariable>
    <ScalarVariable name="idle_speed" valueReference="23" description="Speed the idle governor holds at zero demand [rad/s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="1" start="83.7758040957278"/>
    </ScalarVariable>
    <ScalarVariable name="idle_gain" valueReference="24" description="Idle governor proportional gain: fuel per cylinder per cycle per rad/s of speed error [kg.s/rad]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.s/rad" min="0" start="1e-6"/>
    </ScalarVariable>
    <ScalarVariable name="idle_integral_time" valueReference="25" description="Idle governor integral time [s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.001" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="governed_speed" valueReference="26" description="Speed where the overspeed governor starts to cut fuel [rad/s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" start="282.7433388230814"/>
    </ScalarVariable>
    <ScalarVariable name="high_idle_speed" valueReference="27" description="Speed where the overspeed governor has cut all fuel [rad/s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" start="314.1592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="turbo_time_constant" valueReference="28" description="Time constant of the turbo lag between nominal and actual boost [s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.001" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="smoke_margin" valueReference="29" description="Fuel the smoke limiter allows at full-load boost, relative to full-load fuel [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1" start="1.05"/>
    </ScalarVariable>
    <ScalarVariable name="firing_speed" valueReference="30" description="Speed above which the engine fires; below it an engine that is on cranks [rad/s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="0" start="31.41592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="starter_torque" valueReference="31" description="Starter torque on the crankshaft while cranking [N.m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0" start="250"/>
    </ScalarVariable>
    <ScalarVariable name="map_cylinders" valueReference="32" description="Cylinders of the engine the fuel map was measured on [1]" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" start="8"/>
    </ScalarVariable>
    <ScalarVariable name="fuel_map_table" valueReference="33" description="Fuel map CSV (speed_rad_s, torque_Nm, fuel_g_s): a file in resources/ or a path" causality="parameter" variability="fixed" initial="exact">
      <String start="engine_7p3L_fuel_map.csv"/>
    </ScalarVariable>
    <ScalarVariable name="torque_curve_table" valueReference="34" description="Full-load and closed-throttle torque CSV (speed_rad_s, max_torque_Nm, closed_throttle_torque_Nm): a file in resources/ or a path" causality="parameter" variability="fixed" initial="exact">
      <String start="engine_7p3L_max_torque.csv"/>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="5" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="6" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="7" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="8" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="9" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="10" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="11" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="12" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="13" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="14" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="15" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="16" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="17" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
      <Unknown index="18" dependencies="1 2 3 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
