//! The one declarative list of the FMI 2.0 functions that take an instance: for each its C
//! signature (checked at compile time against the standard's header through fmi-sys), the named
//! set of states it is allowed in, and its body. [`Call`](super::calls::Call) and its state table
//! are generated from this list, and so is every exported function (by
//! [`export_fmi2!`](crate::export_fmi2)); fmi2GetTypesPlatform, fmi2GetVersion and
//! fmi2Instantiate, which take no instance, are in `export.rs`. The allowed sets are in
//! [`sets`](super::sets).
//!
//! A body runs inside the guard (live-instance lookup, state check, call logging, panic
//! catching) with `inst: &mut Instance<M>`; it returns `FmiResult`. Arguments keep the names of
//! the standard's header.

#[doc(hidden)]
#[macro_export]
macro_rules! fmi2_functions {
    ($callback:ident { $($extra:tt)* }) => {
        $crate::$callback! { { $($extra)* }

        // ----- common functions ------------------------------------------------------------
        fmi2SetDebugLogging(loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String)
            in ALL_BUT_FATAL => |inst| {
                let names = $crate::ffi::strings(categories, nCategories, "categories")?;
                inst.set_debug_logging(loggingOn != 0, &names)
            };
        fmi2FreeInstance() -> void in SETTLED => |inst| inst.free();
        fmi2SetupExperiment(toleranceDefined: fmi2Boolean, tolerance: fmi2Real, startTime: fmi2Real,
                            stopTimeDefined: fmi2Boolean, stopTime: fmi2Real)
            in INSTANTIATED => |inst| inst.setup_experiment(
                (toleranceDefined != 0).then_some(tolerance),
                startTime,
                (stopTimeDefined != 0).then_some(stopTime),
            );
        fmi2EnterInitializationMode() in INSTANTIATED => |inst| inst.enter_initialization_mode();
        fmi2ExitInitializationMode() in INITIALIZATION_MODE => |inst| inst.exit_initialization_mode();
        fmi2Terminate() in TERMINABLE => |inst| inst.terminate();
        fmi2Reset() in SETTLED => |inst| inst.reset();

        fmi2GetReal(vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real)
            in READABLE => |inst| inst.get_real(
                $crate::ffi::slice(vr, nvr, "vr")?,
                $crate::ffi::slice_mut(value, nvr, "value")?,
            );
        fmi2GetInteger(vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer)
            in READABLE => |inst| inst.get_integer(
                $crate::ffi::slice(vr, nvr, "vr")?,
                $crate::ffi::slice_mut(value, nvr, "value")?,
            );
        fmi2GetBoolean(vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean)
            in READABLE => |inst| {
                let vrs = $crate::ffi::slice(vr, nvr, "vr")?;
                inst.get_boolean_ints(vrs, $crate::ffi::slice_mut(value, nvr, "value")?)
            };
        fmi2GetString(vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String)
            in READABLE => |inst| {
                $crate::ffi::slice_mut(value, nvr, "value")?;
                inst.refuse_type($crate::ffi::slice(vr, nvr, "vr")?, "String")
            };
        fmi2SetReal(vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real)
            in WRITABLE => |inst| inst.set_real(
                $crate::ffi::slice(vr, nvr, "vr")?,
                $crate::ffi::slice(value, nvr, "value")?,
            );
        fmi2SetInteger(vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer)
            in WRITABLE => |inst| inst.set_integer(
                $crate::ffi::slice(vr, nvr, "vr")?,
                $crate::ffi::slice(value, nvr, "value")?,
            );
        fmi2SetBoolean(vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean)
            in WRITABLE => |inst| {
                let values = $crate::ffi::slice(value, nvr, "value")?;
                inst.set_boolean_ints($crate::ffi::slice(vr, nvr, "vr")?, values)
            };
        fmi2SetString(vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String)
            in WRITABLE => |inst| {
                $crate::ffi::slice(value, nvr, "value")?;
                inst.refuse_type($crate::ffi::slice(vr, nvr, "vr")?, "String")
            };

        fmi2GetFMUstate(FMUstate: *mut fmi2FMUstate) in SETTLED => |inst| {
            $crate::ffi::not_null(FMUstate, "FMUstate")?;
            let existing = *FMUstate;
            let handle = inst.get_fmu_state((!existing.is_null()).then(|| existing.addr()))?;
            $crate::ffi::write(FMUstate, ::std::ptr::without_provenance_mut(handle), "FMUstate")
        };
        fmi2SetFMUstate(FMUstate: fmi2FMUstate) in SETTLED => |inst| inst.set_fmu_state(FMUstate.addr());
        fmi2FreeFMUstate(FMUstate: *mut fmi2FMUstate) in SETTLED => |inst| {
            if FMUstate.is_null() || (*FMUstate).is_null() {
                return Ok(()); // nothing to free
            }
            inst.free_fmu_state((*FMUstate).addr())?;
            $crate::ffi::write(FMUstate, ::std::ptr::null_mut(), "FMUstate")
        };
        fmi2SerializedFMUstateSize(FMUstate: fmi2FMUstate, size: *mut usize) in SETTLED => |inst| {
            let bytes = inst.serialize_fmu_state(FMUstate.addr())?;
            $crate::ffi::write(size, bytes.len(), "size")
        };
        fmi2SerializeFMUstate(FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize)
            in SETTLED => |inst| {
                let bytes = inst.serialize_fmu_state(FMUstate.addr())?;
                if size < bytes.len() {
                    return Err($crate::status::FmiError::refused(format!(
                        "size = {size} is smaller than fmi2SerializedFMUstateSize = {}",
                        bytes.len()
                    )));
                }
                let out = $crate::ffi::slice_mut(serializedState.cast::<u8>(), bytes.len(), "serializedState")?;
                out.copy_from_slice(&bytes);
                Ok(())
            };
        fmi2DeSerializeFMUstate(serializedState: *const fmi2Byte, size: usize, FMUstate: *mut fmi2FMUstate)
            in SETTLED => |inst| {
                $crate::ffi::not_null(FMUstate, "FMUstate")?;
                let bytes = $crate::ffi::slice(serializedState.cast::<u8>(), size, "serializedState")?;
                let handle = inst.deserialize_fmu_state(bytes)?;
                $crate::ffi::write(FMUstate, ::std::ptr::without_provenance_mut(handle), "FMUstate")
            };
        fmi2GetDirectionalDerivative(vUnknown_ref: *const fmi2ValueReference, nUnknown: usize,
                                     vKnown_ref: *const fmi2ValueReference, nKnown: usize,
                                     dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real)
            in READABLE => |inst| $crate::status::capability(
                $crate::CO_SIMULATION.provides_directional_derivative,
                "providesDirectionalDerivative = false",
            );

        // ----- model exchange ----------------------------------------------------------------
        fmi2EnterEventMode() in EVENT_OR_CONTINUOUS => |inst| inst.enter_event_mode();
        fmi2NewDiscreteStates(fmi2eventInfo: *mut fmi2EventInfo) in EVENT_MODE => |inst| {
            $crate::ffi::not_null(fmi2eventInfo, "fmi2eventInfo")?;
            let info = inst.update_discrete_states()?;
            let next = info.next_event_time;
            let event_info = fmi2EventInfo {
                newDiscreteStatesNeeded: fmi2False as fmi2Boolean,
                terminateSimulation: fmi2False as fmi2Boolean,
                nominalsOfContinuousStatesChanged: fmi2False as fmi2Boolean,
                valuesOfContinuousStatesChanged: fmi2False as fmi2Boolean,
                nextEventTimeDefined: fmi2Boolean::from(next.is_some()),
                nextEventTime: next.unwrap_or(0.0),
            };
            $crate::ffi::write(fmi2eventInfo, event_info, "fmi2eventInfo")
        };
        fmi2EnterContinuousTimeMode() in EVENT_MODE => |inst| inst.enter_continuous_time_mode();
        fmi2CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
                                    enterEventMode: *mut fmi2Boolean, terminateSimulation: *mut fmi2Boolean)
            in CONTINUOUS_TIME_MODE => |inst| {
                $crate::ffi::not_null(enterEventMode, "enterEventMode")?;
                $crate::ffi::not_null(terminateSimulation, "terminateSimulation")?;
                inst.completed_integrator_step()?;
                $crate::ffi::write(enterEventMode, fmi2False as fmi2Boolean, "enterEventMode")?;
                $crate::ffi::write(terminateSimulation, fmi2False as fmi2Boolean, "terminateSimulation")
            };
        fmi2SetTime(time: fmi2Real) in EVENT_OR_CONTINUOUS => |inst| inst.set_time(time);
        fmi2SetContinuousStates(x: *const fmi2Real, nx: usize) in CONTINUOUS_TIME_MODE
            => |inst| inst.set_continuous_states($crate::ffi::slice(x, nx, "x")?);
        fmi2GetDerivatives(derivatives: *mut fmi2Real, nx: usize) in ME_DERIVATIVES
            => |inst| inst.get_derivatives($crate::ffi::slice_mut(derivatives, nx, "derivatives")?);
        fmi2GetEventIndicators(eventIndicators: *mut fmi2Real, ni: usize) in ME_STATES
            => |inst| inst.get_event_indicators($crate::ffi::slice_mut(eventIndicators, ni, "eventIndicators")?);
        fmi2GetContinuousStates(x: *mut fmi2Real, nx: usize) in ME_STATES
            => |inst| inst.get_continuous_states($crate::ffi::slice_mut(x, nx, "x")?);
        fmi2GetNominalsOfContinuousStates(x_nominal: *mut fmi2Real, nx: usize) in ME_NOMINALS
            => |inst| inst.get_nominals($crate::ffi::slice_mut(x_nominal, nx, "x_nominal")?);

        // ----- co-simulation ---------------------------------------------------------------
        fmi2SetRealInputDerivatives(vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer,
                                    value: *const fmi2Real)
            in CS_WRITABLE => |inst| $crate::status::capability(
                $crate::CO_SIMULATION.can_interpolate_inputs,
                "canInterpolateInputs = false (inputs are held over a step)",
            );
        fmi2GetRealOutputDerivatives(vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer,
                                     value: *mut fmi2Real)
            in AFTER_A_STEP => |inst| $crate::status::capability(
                $crate::CO_SIMULATION.max_output_derivative_order > 0,
                "maxOutputDerivativeOrder = 0",
            );
        fmi2DoStep(currentCommunicationPoint: fmi2Real, communicationStepSize: fmi2Real,
                   noSetFMUStatePriorToCurrentPoint: fmi2Boolean)
            in STEP_COMPLETE => |inst| inst.do_step(currentCommunicationPoint, communicationStepSize);
        fmi2CancelStep() in STEP_IN_PROGRESS => |inst| $crate::status::capability(
            $crate::CO_SIMULATION.can_run_asynchronuously,
            "canRunAsynchronuously = false",
        );
        fmi2GetStatus(s: fmi2StatusKind, value: *mut fmi2Status) in STATUS_QUERY => |inst| {
            $crate::ffi::not_null(value, "value")?;
            Err($crate::fmi2::export::status_not_available(s))
        };
        fmi2GetRealStatus(s: fmi2StatusKind, value: *mut fmi2Real) in STATUS_QUERY => |inst| {
            if s != fmi2StatusKind_fmi2LastSuccessfulTime {
                return Err($crate::fmi2::export::status_not_available(s));
            }
            $crate::ffi::write(value, inst.last_successful_time(), "value")
        };
        fmi2GetIntegerStatus(s: fmi2StatusKind, value: *mut fmi2Integer) in STATUS_QUERY => |inst| {
            $crate::ffi::not_null(value, "value")?;
            Err($crate::fmi2::export::status_not_available(s))
        };
        fmi2GetBooleanStatus(s: fmi2StatusKind, value: *mut fmi2Boolean) in STATUS_QUERY => |inst| {
            if s != fmi2StatusKind_fmi2Terminated {
                return Err($crate::fmi2::export::status_not_available(s));
            }
            // The FMU never asks the master to end the simulation.
            $crate::ffi::write(value, fmi2False as fmi2Boolean, "value")
        };
        fmi2GetStringStatus(s: fmi2StatusKind, value: *mut fmi2String) in STATUS_QUERY => |inst| {
            $crate::ffi::not_null(value, "value")?;
            Err($crate::fmi2::export::status_not_available(s))
        };
        }
    };
}
