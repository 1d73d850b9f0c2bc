<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hevesim.Motor" guid="{e21c7fe6-27c9-5557-b030-64d9a7cc2e3d}" description="49 kW permanent-magnet motor/controller (ADVISOR MC_PM49): efficiency map, motoring/generating envelopes, battery-limited torque, first-order torque lag and bus current as in the paper's eq. (1)-(3)" version="0.1.0" generationTool="hevesim fmi-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hevesim_motor" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="%" factor="100"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
      <DisplayUnit name="kW" factor="0.001"/>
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
    <ScalarVariable name="torque_request" valueReference="0" description="Requested shaft torque, positive propelling, negative generating [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="speed" valueReference="1" description="Motor shaft speed [rad/s]" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="bus_voltage" valueReference="2" description="DC bus (battery terminal) voltage e_tb [V]" causality="input" variability="continuous">
      <Real unit="V" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="max_discharge_power" valueReference="3" description="Power the battery can deliver, &gt;= 0; 1 MW when unconnected [W]" causality="input" variability="continuous">
      <Real unit="W" displayUnit="kW" start="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="max_charge_power" valueReference="4" description="Power the battery can accept, &gt;= 0; 1 MW when unconnected [W]" causality="input" variability="continuous">
      <Real unit="W" displayUnit="kW" start="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="torque" valueReference="5" description="Shaft torque delivered, positive propelling, negative generating [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="current" valueReference="6" description="Bus current drawn from the battery, eq. (3); positive motoring [A]" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="electrical_power" valueReference="7" description="Electrical power drawn from the bus, negative when generating [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="mechanical_power" valueReference="8" description="Shaft power torque * speed, negative when generating [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="efficiency" valueReference="9" description="Shaft-to-bus efficiency at the present operating point [1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="max_torque" valueReference="10" description="Largest torque allowed now: min(envelope, battery limit), &gt;= 0 [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="min_torque" valueReference="11" description="Most negative torque allowed now: max(envelope, battery limit), &lt;= 0 [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="max_torque_limit" valueReference="12" description="What bounds max_torque: 0 none, 1 envelope, 2 battery, 3 undervoltage, 4 overspeed" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="min_torque_limit" valueReference="13" description="What bounds min_torque: 0 none, 1 envelope, 2 battery, 3 undervoltage, 4 overspeed" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="scale" valueReference="14" description="Torque scale of the motor: 1 is the 49 kW MC_PM49 [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="time_constant" valueReference="15" description="Time constant 1/lambda_m of the torque response [s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="max_speed" valueReference="16" description="Highest speed the drive runs at [rad/s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="0.001" start="890.117918517108"/>
    </ScalarVariable>
    <ScalarVariable name="min_voltage" valueReference="17" description="Lowest bus voltage the controller works at [V]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="V" min="0.001" start="60"/>
    </ScalarVariable>
    <ScalarVariable name="efficiency_table" valueReference="18" description="Efficiency map CSV (speed_rad_s, torque_Nm, efficiency): a file in resources/ or a path" causality="parameter" variability="fixed" initial="exact">
      <String start="motor_pm49_efficiency_map.csv"/>
    </ScalarVariable>
    <ScalarVariable name="limits_table" valueReference="19" description="Torque envelope CSV (speed_rad_s, max_motoring_torque_Nm, max_generating_torque_Nm): a file in resources/ or a path" causality="parameter" variability="fixed" initial="exact">
      <String start="motor_pm49_torque_limits.csv"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="7" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="8" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="9" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="10" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="11" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="12" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="13" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
      <Unknown index="14" dependencies="1 2 3 4 5 15 16 17 18 19 20"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
