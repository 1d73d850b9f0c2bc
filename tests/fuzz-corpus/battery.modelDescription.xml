<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hevesim.Battery" guid="{9ebb94c7-4d49-5cb4-9e77-f50ada64d423}" description="Lead-acid pack: modules in series, Voc and charge/discharge resistance vs SOC (ADVISOR ESS_PB25 Hawker Genesis 12 V 25 Ah by default), two RC branches (terminal ohmic Rb, polarization Cp, incipient Ci), coulombic efficiency on charge" version="0.1.0" generationTool="hevesim fmi-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hevesim_battery" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="%" factor="100"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="A.h">
      <BaseUnit s="1" A="1" factor="3600"/>
    </Unit>
    <Unit name="F">
      <BaseUnit kg="-1" m="-2" s="4" A="2"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
      <DisplayUnit name="kW" factor="0.001"/>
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
    <ScalarVariable name="current" valueReference="0" description="Bus current drawn from the pack, positive when discharging [A]" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="terminal_voltage" valueReference="1" description="Pack terminal voltage e_tb [V]" causality="output" variability="continuous" initial="calculated">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="soc" valueReference="2" description="State of charge, fraction of capacity [1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="open_circuit_voltage" valueReference="3" description="Pack open-circuit voltage Voc(SOC) [V]" causality="output" variability="continuous" initial="calculated">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="polarization_voltage" valueReference="4" description="Voltage across the polarization branch Cp, positive when discharging [V]" causality="output" variability="continuous" initial="calculated">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="incipient_voltage" valueReference="5" description="Voltage across the incipient branch Ci, positive when discharging [V]" causality="output" variability="continuous" initial="calculated">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="max_discharge_power" valueReference="6" description="Sustained power the pack can deliver at its terminals within the voltage and SOC limits, &gt;= 0 [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="max_charge_power" valueReference="7" description="Sustained power the pack can accept at its terminals within the voltage and SOC limits, &gt;= 0 [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="terminal_power" valueReference="8" description="Electrical power delivered at the terminals e_tb * i, positive when discharging [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="loss_power" valueReference="9" description="Power dissipated in Rb and the two RC branches [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="chemical_power" valueReference="10" description="Power drawn from the chemistry: Voc times the SOC-changing current, negative when charging [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="coulombic_loss_power" valueReference="11" description="Charging power lost to the coulombic inefficiency [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="module_count" valueReference="12" description="Number of modules in series [1]" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" start="25"/>
    </ScalarVariable>
    <ScalarVariable name="capacity" valueReference="13" description="Module (and pack) capacity [A.h]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A.h" min="0.001" start="25"/>
    </ScalarVariable>
    <ScalarVariable name="soc_initial" valueReference="14" description="State of charge at the start time [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="coulombic_efficiency" valueReference="15" description="Fraction of charging current stored as charge [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="ohmic_resistance" valueReference="16" description="Terminal ohmic resistance Rb per module; must stay below the module map's smallest resistance [Ohm]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" min="0" start="0.006"/>
    </ScalarVariable>
    <ScalarVariable name="polarization_share" valueReference="17" description="Share of R(SOC) - Rb in the polarization branch; the rest is in the incipient branch [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="0.999" start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="polarization_capacitance" valueReference="18" description="Polarization capacitance Cp per module [F]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="F" min="1e-6" start="12000"/>
    </ScalarVariable>
    <ScalarVariable name="incipient_capacitance" valueReference="19" description="Incipient capacitance Ci per module [F]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="F" min="1e-6" start="1000"/>
    </ScalarVariable>
    <ScalarVariable name="min_module_voltage" valueReference="20" description="Lowest module terminal voltage allowed when discharging [V]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="V" min="0.1" start="9.5"/>
    </ScalarVariable>
    <ScalarVariable name="max_module_voltage" valueReference="21" description="Highest module terminal voltage allowed when charging [V]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="V" min="0.1" start="16.5"/>
    </ScalarVariable>
    <ScalarVariable name="soc_min" valueReference="22" description="SOC at which the available discharge power reaches zero [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="soc_max" valueReference="23" description="SOC at which the accepted charge power reaches zero [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="soc_taper" valueReference="24" description="SOC band over which the available power tapers to zero at soc_min and soc_max [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1e-6" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="module_table" valueReference="25" description="Module map CSV (columns soc, open_circuit_voltage_V, discharge_resistance_ohm, charge_resistance_ohm): a file in resources/ or a path" causality="parameter" variability="fixed" initial="exact">
      <String start="battery_module_pb25.csv"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="3" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="4" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="5" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="6" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="7" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="8" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="9" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="10" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="11" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
      <Unknown index="12" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
