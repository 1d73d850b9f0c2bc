<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hevesim.Controller" guid="{b4dc63f6-a57a-5476-878a-19ec2be4dd9f}" description="Driver (IVS speed follower with feed-forward and anti-windup PI), drive cycles (UDDS/FUDS, heavy-duty UDDS, 0-60 and 30-50 mph launches, or a user CSV), the ADVISOR speed/load shift schedule, and the power management: conventional or the paper's rule-based strategy" version="0.1.0" generationTool="hevesim fmi-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hevesim_controller" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="%" factor="100"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
      <DisplayUnit name="kW" factor="0.001"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="g" factor="1000"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mph" factor="2.2369362920544025"/>
      <DisplayUnit name="km/h" factor="3.6"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="s/m">
      <BaseUnit m="-1" s="1"/>
    </Unit>
    <Unit name="s2/m">
      <BaseUnit m="-1" s="2"/>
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
    <ScalarVariable name="vehicle_speed" valueReference="0" description="Vehicle speed [m/s]" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mph" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="engine_speed" valueReference="1" description="Engine speed [rad/s]" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="83.8"/>
    </ScalarVariable>
    <ScalarVariable name="engine_max_torque" valueReference="2" description="Engine's steady full-load torque at its present speed [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="500"/>
    </ScalarVariable>
    <ScalarVariable name="engine_closed_throttle_torque" valueReference="3" description="Engine's closed-throttle torque at its present speed, &lt;= 0 [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="-60"/>
    </ScalarVariable>
    <ScalarVariable name="output_speed" valueReference="4" description="Transmission output speed [rad/s]" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="gear" valueReference="5" description="Gear the transmission has engaged: 0 in neutral or while shifting" causality="input" variability="discrete">
      <Integer min="0" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="motor_speed" valueReference="6" description="Motor shaft speed [rad/s]" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="soc" valueReference="7" description="Battery state of charge [1]" causality="input" variability="continuous">
      <Real unit="1" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="motor_max_torque" valueReference="8" description="Largest motor torque allowed now (envelope and battery discharge limit), &gt;= 0 [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="motor_min_torque" valueReference="9" description="Most negative motor torque allowed now (envelope and battery charge limit), &lt;= 0 [N.m]" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pedal_input" valueReference="10" description="Accelerator pedal of an external driver, used when driver = external [1]" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="brake_input" valueReference="11" description="Brake pedal of an external driver, used when driver = external [1]" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="engine_torque_demand" valueReference="12" description="Brake torque asked of the engine; at or below closed throttle = fuel cut [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="engine_on" valueReference="13" description="Engine fuelled (false = off, transmission in neutral)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="gear_command" valueReference="14" description="Gear asked of the transmission: 0 neutral, 1-4" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="motor_torque_request" valueReference="15" description="Torque asked of the motor, positive propelling [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="brake_torque" valueReference="16" description="Friction brake torque asked at the wheels, &gt;= 0 [N.m]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="17" description="Power manager mode: 1 normal, 2 charging, 3 braking, 4 conventional" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="rule" valueReference="18" description="Row of the paper's rule table used: 11-14 = A1-A4, 21-23 = B1-B3, 31-32 = C1-C2, 0 none" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="power_request" valueReference="19" description="Power request P_req: from the pedal, negative when braking [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="total_power" valueReference="20" description="P_tot: the request plus the recharge power when charging [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="engine_power_command" valueReference="21" description="Engine power command P_e [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="motor_power_command" valueReference="22" description="Motor power command P_m, negative generating [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="brake_power_command" valueReference="23" description="Friction brake power command P_b, &lt;= 0 [W]" causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="kW"/>
    </ScalarVariable>
    <ScalarVariable name="cycle_speed" valueReference="24" description="Speed the drive cycle asks for now [m/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mph"/>
    </ScalarVariable>
    <ScalarVariable name="speed_error" valueReference="25" description="Cycle speed minus vehicle speed [m/s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mph"/>
    </ScalarVariable>
    <ScalarVariable name="pedal" valueReference="26" description="Driver's accelerator pedal [1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="brake_pedal" valueReference="27" description="Driver's brake pedal [1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="tracking_saturated" valueReference="28" description="Full pedal is not enough to follow the cycle" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="charge_flag" valueReference="29" description="Rule-based recharge mode flag (set below soc_min, cleared above soc_max)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="engine_limit" valueReference="30" description="Engine torque command clipped: 0 no, 1 full load, 2 closed throttle" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="motor_limit" valueReference="31" description="Motor torque command clipped: 0 no, 1 upper (envelope or battery), 2 lower" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="cycle_duration" valueReference="32" description="End time of the drive cycle [s]" causality="output" variability="continuous" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="strategy" valueReference="33" description="Power management: 1 conventional (pedal = engine torque between closed throttle and full load), 2 rule_based (the paper's rules: normal, charging, braking modes), 3 dp_policy (a DP policy table from dp_policy_file, replayed in closed loop)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="driver" valueReference="34" description="Who drives: 1 cycle (the IVS follows the drive cycle), 2 external (pedal_input and brake_input: another driver model, a human, a test)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="cycle" valueReference="35" description="Drive cycle: udds (= fuds), udds_hdv, accel_0_60, accel_30_50, or a CSV path with time_s and speed_m_s (or speed_mph)" causality="parameter" variability="fixed" initial="exact">
      <String start="udds"/>
    </ScalarVariable>
    <ScalarVariable name="dp_policy_file" valueReference="36" description="Policy file written by `hevesim dp --policy`, for strategy dp_policy" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="dp_soc_gain" valueReference="37" description="dp_policy: engine power added per unit SOC below the DP's planned SOC [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="0" start="10000000"/>
    </ScalarVariable>
    <ScalarVariable name="ratio_set" valueReference="38" description="Gear ratios the shift schedule reads input speed with, as the driveline's: 1 conventional (3.45 / 2.24 / 1.41 / 1.00), 2 hybrid (2.59 / 1.68 / 1.06 / 0.75)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="p_e_on" valueReference="39" description="Rule-based 'engine on' power line P_e_on [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="0" start="22400"/>
    </ScalarVariable>
    <ScalarVariable name="p_m_a" valueReference="40" description="Rule-based 'motor assist' power line P_m_a [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="0" start="104400"/>
    </ScalarVariable>
    <ScalarVariable name="p_ch" valueReference="41" description="Rule-based recharge power P_ch [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="0" start="10000"/>
    </ScalarVariable>
    <ScalarVariable name="p_m_max" valueReference="42" description="Rule-based motor maximum power P_m_max [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="0" start="49000"/>
    </ScalarVariable>
    <ScalarVariable name="p_e_max" valueReference="43" description="Rule-based engine maximum power P_e_max [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="0" start="117074.90000000001"/>
    </ScalarVariable>
    <ScalarVariable name="p_m_min" valueReference="44" description="Rule-based regenerative braking capacity P_m_min, &lt;= 0 [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" max="0" start="-45000"/>
    </ScalarVariable>
    <ScalarVariable name="soc_min" valueReference="45" description="Rule-based SOC_min: charging starts below it [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.55"/>
    </ScalarVariable>
    <ScalarVariable name="soc_max" valueReference="46" description="Rule-based SOC_max: charging stops above it [1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="engine_min_on_time" valueReference="47" description="Once started, the hybrid's engine runs at least this long [s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="engine_rated_power" valueReference="48" description="Rated engine power for the conventional driver's full-pedal force [W]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="1" start="156597"/>
    </ScalarVariable>
    <ScalarVariable name="driver_kp" valueReference="49" description="Driver proportional gain: pedal per m/s of speed error [s/m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s/m" min="0" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="driver_ki" valueReference="50" description="Driver integral gain: pedal per m of accumulated speed error [s2/m]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s2/m" min="0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="driver_preview" valueReference="51" description="How far ahead the driver reads the cycle's acceleration [s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.001" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="driver_mass" valueReference="52" description="Mass the driver expects, with the wheels' rotational inertia [kg]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" start="7367.3022739955395"/>
    </ScalarVariable>
    <ScalarVariable name="shift_min_interval" valueReference="53" description="Shortest time between two shifts of the schedule [s]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="15" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="16" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="17" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="18" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="19" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="20" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="21" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="22" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="23" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="24" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="25" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="26" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="27" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="28" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="29" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="30" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="31" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="32" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
      <Unknown index="33" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
