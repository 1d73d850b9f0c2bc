<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hevesim.Driveline" guid="{b7bb80a3-615c-5230-a27e-6e014623c3c2}" description="Torque converter (JDM/ADVISOR shape, medium-duty capacity), 4-speed automatic with the paper's ratio sets, efficiencies and churning losses and a torque-interrupting shift, post-transmission motor coupling, compliant propshaft, differential 3.21 with axle churning, compliant driveshafts (paper Table 2)" version="0.1.0" generationTool="hevesim fmi-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hevesim_driveline" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
      <DisplayUnit name="kW" factor="0.001"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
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
    <ScalarVariable name="engine_speed" valueReference="0" description="Engine (converter pump) speed [rad/s]" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="motor_torque" valueReference="1" description="Motor shaft torque, positive propelling [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_speed" valueReference="2" description="Driven-wheel speed [rad/s]" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="gear_command" valueReference="3" description="Gear asked for: 0 neutral, 1-4; a change to a gear takes shift_time without torque" causality="input" variability="discrete">
      <Integer min="0" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="pump_torque" valueReference="4" description="Load on the engine: converter pump torque plus the transmission charging pump [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="axle_torque" valueReference="5" description="Torque of both driveshafts on the driven wheels [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="propshaft_torque" valueReference="6" description="Torque in the propshaft [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="propshaft_twist" valueReference="7" description="Propshaft twist [rad]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="driveshaft_twist" valueReference="8" description="Driveshaft twist (both shafts, at the axle) [rad]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="motor_speed" valueReference="9" description="Motor shaft speed [rad/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="output_speed" valueReference="10" description="Transmission output speed [rad/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="turbine_speed" valueReference="11" description="Converter turbine (transmission input) speed [rad/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="rpm"/>
    </ScalarVariable>
    <ScalarVariable name="gear" valueReference="12" description="Gear transmitting torque now: 0 in neutral and during a shift" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="shifting" valueReference="13" description="A shift is in progress (no torque through the gearbox)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="speed_ratio" valueReference="14" description="Converter speed ratio turbine/pump [1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="torque_ratio" valueReference="15" description="Converter torque ratio turbine/pump [1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="converter_loss_power" valueReference="16" description="Power lost in the torque converter [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="gear_loss_power" valueReference="17" description="Power lost in the gear mesh (gear efficiency) [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="churning_loss_power" valueReference="18" description="Power lost to transmission churning (R1x, R2x) [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="charging_pump_loss_power" valueReference="19" description="Power taken by the transmission charging pump [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="coupling_loss_power" valueReference="20" description="Power lost in the motor coupling [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="differential_loss_power" valueReference="21" description="Power lost in the differential mesh [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="axle_churning_loss_power" valueReference="22" description="Power lost to axle churning (R0, R1) [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="damping_loss_power" valueReference="23" description="Power dissipated by propshaft and driveshaft damping [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="engine_power" valueReference="24" description="Power taken from the engine: pump_torque * engine_speed [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="motor_power" valueReference="25" description="Power taken from the motor shaft [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="axle_power" valueReference="26" description="Power delivered to the wheels: axle_torque * wheel_speed [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="shift_loss_energy" valueReference="27" description="Energy dissipated by shift clutches since the start [J]" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="stored_energy" valueReference="28" description="Kinetic energy of the rotating parts plus shaft strain energy [J]" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="ratio_set" valueReference="29" description="Gear ratios (paper Table 2): 1 conventional (3.45 / 2.24 / 1.41 / 1.00, 7.3 L V8), 2 hybrid (2.59 / 1.68 / 1.06 / 0.75, hybrid V6)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="shift_time" valueReference="30" description="Time without torque while a shift is made [s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="converter_k_scale" valueReference="31" description="Multiplier on the JDM converter's capacity factor K [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" start="0.535"/>
    </ScalarVariable>
    <ScalarVariable name="charging_pump_torque" valueReference="32" description="Transmission fluid charging pump torque at engine speed (paper: 6.12) [N.m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0" start="6.12"/>
    </ScalarVariable>
    <ScalarVariable name="turbine_inertia" valueReference="33" description="Turbine and transmission input inertia (paper: 0.068) [kg.m2]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-6" start="0.068"/>
    </ScalarVariable>
    <ScalarVariable name="output_inertia" valueReference="34" description="Transmission output and front propshaft inertia [kg.m2]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-6" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="motor_inertia" valueReference="35" description="Motor rotor inertia; 0 for a truck without motor [kg.m2]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0" start="0.0507"/>
    </ScalarVariable>
    <ScalarVariable name="motor_ratio" valueReference="36" description="Motor speed over transmission output speed [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" start="3.5"/>
    </ScalarVariable>
    <ScalarVariable name="motor_coupling_efficiency" valueReference="37" description="Efficiency of the motor coupling [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1" start="0.98"/>
    </ScalarVariable>
    <ScalarVariable name="propshaft_stiffness" valueReference="38" description="Propshaft torsional stiffness [N.m/rad]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" min="1" start="15000"/>
    </ScalarVariable>
    <ScalarVariable name="propshaft_damping" valueReference="39" description="Propshaft torsional damping [N.m.s/rad]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="pinion_inertia" valueReference="40" description="Pinion, rear propshaft and differential inertia at the pinion [kg.m2]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-6" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="differential_ratio" valueReference="41" description="Differential drive ratio (paper: 3.21) [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" start="3.21"/>
    </ScalarVariable>
    <ScalarVariable name="differential_efficiency" valueReference="42" description="Differential efficiency (paper: 0.96) [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1" start="0.96"/>
    </ScalarVariable>
    <ScalarVariable name="axle_churn_constant" valueReference="43" description="Axle churning R0 at the axle (paper: 8.34) [N.m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0" start="8.34"/>
    </ScalarVariable>
    <ScalarVariable name="axle_churn_linear" valueReference="44" description="Axle churning R1 at the axle (paper: 0.04087) [N.m.s/rad]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="0.04087"/>
    </ScalarVariable>
    <ScalarVariable name="driveshaft_stiffness" valueReference="45" description="Both driveshafts together, torsional stiffness at the axle [N.m/rad]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" min="1" start="30000"/>
    </ScalarVariable>
    <ScalarVariable name="driveshaft_damping" valueReference="46" description="Both driveshafts together, torsional damping at the axle [N.m.s/rad]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="converter_drive_table" valueReference="47" description="Converter drive CSV (speed_ratio, torque_ratio, K_input_rad_s_per_sqrtNm): a file in resources/ or a path" causality="parameter" variability="fixed" initial="exact">
      <String start="torque_converter_jdm_auto4.csv"/>
    </ScalarVariable>
    <ScalarVariable name="converter_coast_table" valueReference="48" description="Converter coast CSV (speed_ratio &gt; 1, torque_ratio, K_input_rad_s_per_sqrtNm): a file in resources/ or a path" causality="parameter" variability="fixed" initial="exact">
      <String start="torque_converter_jdm_coast.csv"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="29" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="6" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="7" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="8" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="9" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="10" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="11" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="12" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="13" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="14" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="15" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="16" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="17" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="18" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="19" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="20" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="21" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="22" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="23" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="24" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="25" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="26" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="27" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="28" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
      <Unknown index="29" dependencies="1 2 3 4 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
