"""Simulated fixed-wing aircraft: JSBSim flight dynamics, an autopilot, and a MAVLink 2 endpoint
that behaves like a real autopilot. MAVLink over UDP loopback is the only interface; this package
imports stdlib, numpy, jsbsim, pymavlink and vehicles/ only (never gcs or services).

Public API (sim.runner):
    SimRunner(aircraft: Sequence[vehicles.VehicleSpec], gcs_host="127.0.0.1", gcs_port=14550,
              speedup=1.0, signing_key=None, ardupilot_home_at_zero=None)
        One process, several aircraft stepped in lock-step. speedup X paces sim time at X times
        wall time; 0 = unpaced. Raises ValueError (duplicate sysid, no initial position, bad
        speed-up, unknown JSBSim model) or OSError (port in use).
        .start() / .stop()      run in a background thread / stop it and close the sockets
        .run_until(stop: threading.Event | None = None, duration: float | None = None)
                                run in the calling thread until stop is set or duration sim-s
        .ports -> {sysid: udp_port}, .vehicle(sysid) -> SimVehicle, .sim_time, .wall_time
        usable as a context manager (stop on exit)
    SimProcess(aircraft, gcs_port=14550, speedup=1.0, duration=None, ready_timeout=30.0,
               signing_key=None)
        The same aircraft in a child `python -m sim` process (specs passed as temporary TOML
        files). .pid, .ports {sysid: port}, .stop() (SIGTERM, then SIGKILL), .kill(); context
        manager.
    main(argv: list[str] | None) -> int
        `python -m sim --vehicle FILE... [--port P] [--speedup X] [--duration S]
        [--autopilot ardupilot|px4] [--signing-key FILE]`; prints one
        "SIM READY id=.. sysid=.. port=.. gcs=127.0.0.1:P" line per aircraft (" signing=on"
        appended when signing); exit 2 with a one-line error on bad input; Ctrl-C or SIGTERM =
        clean shutdown, exit 0.
    build_parser(prog) -> argparse.ArgumentParser   the options above, for reuse.
    Build specs in memory with vehicles.from_scenario_values(...) or vehicles.default_spec(id).

The vehicle as seen over MAVLink (sim.vehicle.SimVehicle):
    * One MAVLink system per aircraft: sysid = vehicles.VehicleSpec.mavlink_sysid (the vehicle
      ID in 1..250, else 1 + (ID - 1) mod 250), component 1, own UDP port on 127.0.0.1, sending
      to 127.0.0.1:P and answering every loopback address that sends it valid MAVLink.
    * Dialects (sim.dialects, chosen by spec.autopilot: "ardupilot" or "px4"; the flight modes
      themselves are sim.modes.FlightMode): MAV_TYPE_FIXED_WING and
      - ArduPilot: MAV_AUTOPILOT_ARDUPILOTMEGA, ArduPlane custom_mode numbers (AUTO 10, RTL 11,
        LOITER 12, TAKEOFF 13, GUIDED 15; CIRCLE 1 taken as LOITER), DO_SET_MODE param2 = the
        number; ArduPlane parameter names. Mission item 0 is home (replaced by home on upload,
        downloaded as home, never flown), AUTO starts at 1, set-current 0 means 1,
        MISSION_CURRENT.total leaves out home, RTL when the mission is complete. That home-at-0
        rule is sim.dialects.ARDUPILOT_HOME_AT_ZERO (SimRunner's ardupilot_home_at_zero); off,
        item 0 is flown and AUTO loiters at the end, as before.
      - PX4: MAV_AUTOPILOT_PX4, custom_mode = main<<16 | sub<<24 (AUTO.MISSION 0x04040000,
        AUTO.LOITER, AUTO.RTL, AUTO.TAKEOFF, AUTO.LAND; GUIDED shows as AUTO.LOITER),
        DO_SET_MODE param2 main / param3 sub; PX4 parameter names; item 0 is the first flown;
        MISSION_START arms and starts at param1; at the end it loiters in AUTO.MISSION.
      mavsdk decodes both (MISSION / HOLD / RETURN_TO_LAUNCH), MAVProxy by name.
    * Starts in the air, armed, in LOITER (circling through its initial position). Arming is
      accepted; a normal disarm in flight is DENIED (accepted on the ground), a forced one
      (param2 21196) pauses the mission. Mode changes: DO_SET_MODE, SET_MODE, MISSION_START.
    * Mission protocol for MISSION, FENCE and RALLY lists (sim.mission_server): item timeout
      250 ms (first item 1500 ms), 5 retries then MISSION_ACK OPERATION_CANCELLED; an item ahead
      of the one wanted is re-requested at once, a duplicate is ignored (as PX4 and mavros do;
      the timeout re-requests if need be); MISSION_COUNT from the same GCS restarts an upload,
      from another GCS is DENIED; error ACKs keep the old list; count 0 or MISSION_CLEAR_ALL
      clears. Seq 0 follows the dialect (ArduPilot: home).
    * Items: NAV_WAYPOINT (param2 acceptance radius, 0 = WP_RADIUS / NAV_ACC_RAD),
      NAV_LOITER_UNLIM/TURNS (param1 turns)/TIME (param1 s from arrival) (param3 radius, sign =
      direction, never tighter than 1.1 turn radii), NAV_TAKEOFF (climb to z), NAV_LAND,
      DO_CHANGE_SPEED, DO_JUMP (param1 item, param2 repeats, -1 for ever; never to home),
      NAV_RETURN_TO_LAUNCH; frames 5/6 (and 0/3); relative altitudes are above home = the ground
      under the launch point (also for an aircraft started in the air). A waypoint counts as
      reached inside its acceptance radius or when the aircraft passes the line through it square
      to the leg; a leg the aircraft is already past the end of (a repeated waypoint, one behind
      it) starts where the aircraft is (ArduPlane's set_next_WP). MISSION_ITEM_REACHED for each
      item done;
      MISSION_CURRENT at 1 Hz and on change as the dialect counts; at the end the aircraft RTLs
      (ArduPilot) or circles the last waypoint (PX4; home after an RTL item).
    * Fence: FENCE_POLYGON_VERTEX_INCLUSION/EXCLUSION (param1 vertex count), FENCE_CIRCLE_*
      (param1 radius), FENCE_RETURN_POINT. Breach = inside any exclusion zone, or outside every
      inclusion zone. FENCE_STATUS at 1 Hz and on change, STATUSTEXT on a breach; then
      ArduPilot FENCE_ACTION 0 report, 1 RTL, 6 GUIDED to the return point (else home),
      FENCE_ENABLE 0 turns it off; PX4 GF_ACTION 0/1 report, 2 hold, 3 return home, 5 land.
    * Commands (COMMAND_LONG and COMMAND_INT, each with COMMAND_ACK): COMPONENT_ARM_DISARM,
      DO_SET_MODE, MISSION_START, DO_SET_MISSION_CURRENT, DO_CHANGE_SPEED, DO_REPOSITION
      (COMMAND_INT by frame; COMMAND_LONG altitude is MSL) -> GUIDED circle, NAV_RETURN_TO_LAUNCH,
      SET_MESSAGE_INTERVAL, GET_MESSAGE_INTERVAL, REQUEST_MESSAGE, GET_HOME_POSITION,
      REQUEST_AUTOPILOT_CAPABILITIES; anything else is UNSUPPORTED. MISSION_SET_CURRENT too.
    * Telemetry, intervals in sim seconds (sim.telemetry.DEFAULT_INTERVALS): HEARTBEAT 1,
      GLOBAL_POSITION_INT 0.25, ATTITUDE 0.25, VFR_HUD 0.5, SYS_STATUS 1, BATTERY_STATUS 1,
      SYSTEM_TIME 1 (time_boot_ms and time_unix_usec run on sim time), MISSION_CURRENT 1,
      HOME_POSITION 5, FENCE_STATUS 1 (when a fence exists); EXTENDED_SYS_STATE and
      AUTOPILOT_VERSION (capabilities, flight_sw_version ArduPlane 4.6.2 / PX4 1.15.0) on
      request. time_boot_ms everywhere is sim time.
    * Parameters (sim.params, the dialect's table): PARAM_REQUEST_LIST/READ/SET, all REAL32.
      ArduPilot: AIRSPEED_CRUISE, ROLL_LIMIT_DEG, WP_RADIUS, WP_LOITER_RAD, RTL_ALTITUDE,
      FENCE_ENABLE, FENCE_ACTION, NAVL1_PERIOD, TKOFF_ALT, ...; FS_GCS_ENABL, FS_LONG_TIMEOUT,
      FS_LONG_ACTN: after that many wall seconds without a GCS HEARTBEAT, continue the AUTO
      mission or RTL. PX4: FW_AIRSPD_TRIM, FW_R_LIM, NAV_ACC_RAD, NAV_LOITER_RAD,
      RTL_RETURN_ALT, NPFG_*, GF_ACTION, MIS_TAKEOFF_ALT; NAV_DLL_ACT (1 hold, 2 return, 3 land)
      after COM_DL_LOSS_T wall seconds. Enum parameters refuse values they do not list. Garbage,
      truncated and corrupt datagrams are dropped and counted in SimVehicle.link.stats; they
      never raise.
    * MAVLink 2 signing (signing_key, 32 bytes; vehicles.signing): every message sent is signed
      (link id 0, timestamps from the wall clock); only messages signed with the key are taken
      in, a stream's timestamps must increase and a new stream may start at most a minute in the
      past. Unsigned (but RADIO_STATUS), wrongly signed, replayed and stale messages are dropped
      before any handler sees them (heartbeats too, so they keep no failsafe away), counted in
      link.stats.rx_rejected and by reason in link.signer.stats.

Inside: sim.fdm (JSBSim at 60 Hz, packaged J3Cub airframe by default), sim.control (bank/pitch
inner loops, altitude and airspeed hold with airspeed priority), sim.guidance (L1 lateral
guidance for lines and circles), sim.modes (the flight modes), sim.autopilot (modes and mission
execution), sim.dialects (each autopilot's numbers, parameter names and mission conventions).
"""
