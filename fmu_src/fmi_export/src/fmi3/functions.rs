//! The one declarative list of the FMI 3.0 functions that take an instance: for each its C
//! signature (checked at compile time against the standard's header through fmi-sys), the named
//! set of states it is allowed in ([`sets`](super::sets)), and its body.
//! [`Call`](super::calls::Call) and every exported function are generated from this list (by
//! [`export_fmi3!`](crate::export_fmi3)); fmi3GetVersion and the three fmi3Instantiate*
//! functions, which take no instance, are in `export.rs`.
//!
//! A body runs inside the guard (live-instance lookup, state check, call logging, panic
//! catching) with `inst: &mut Instance<M>` and the same instance methods as FMI 2.0's bodies;
//! it returns `FmiResult`. Arguments keep the names of the standard's header.

#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_functions {
    ($callback:ident { $($extra:tt)* }) => {
        $crate::$callback! { { $($extra)* }

        // ----- common functions ------------------------------------------------------------
        fmi3SetDebugLogging(loggingOn: fmi3Boolean, nCategories: usize, categories: *const fmi3String)
            in ANY => |inst| {
                let names = $crate::ffi::strings(categories, nCategories, "categories")?;
                inst.set_debug_logging(loggingOn, &names)
            };
        fmi3FreeInstance() -> void in ANY => |inst| inst.free();
        fmi3EnterInitializationMode(toleranceDefined: fmi3Boolean, tolerance: fmi3Float64, startTime: fmi3Float64,
                                    stopTimeDefined: fmi3Boolean, stopTime: fmi3Float64)
            in INSTANTIATED => |inst| {
                inst.setup_experiment(toleranceDefined.then_some(tolerance), startTime, stopTimeDefined.then_some(stopTime))?;
                inst.enter_initialization_mode()
            };
        fmi3ExitInitializationMode() in INITIALIZATION_MODE => |inst| inst.exit_initialization_mode();
        fmi3EnterEventMode() in ENTER_EVENT_MODE => |inst| {
            if inst.interface == $crate::state_machine::Interface::CoSimulation {
                return $crate::status::capability(false, "hasEventMode = false (Co-Simulation steps without event mode)");
            }
            inst.enter_event_mode()
        };
        fmi3Terminate() in TERMINABLE => |inst| inst.terminate();
        fmi3Reset() in ALL_BUT_FATAL => |inst| inst.reset();

        // ----- the three types of this layer's variables -------------------------------------
        fmi3GetFloat64(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                       values: *mut fmi3Float64, nValues: usize)
            in READABLE => |inst| {
                inst.check_values(nValueReferences, nValues)?;
                inst.get_real(
                    $crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?,
                    $crate::ffi::slice_mut(values, nValues, "values")?,
                )
            };
        fmi3GetInt32(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                     values: *mut fmi3Int32, nValues: usize)
            in READABLE => |inst| {
                inst.check_values(nValueReferences, nValues)?;
                inst.get_integer(
                    $crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?,
                    $crate::ffi::slice_mut(values, nValues, "values")?,
                )
            };
        fmi3GetBoolean(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                       values: *mut fmi3Boolean, nValues: usize)
            in READABLE => |inst| {
                inst.check_values(nValueReferences, nValues)?;
                inst.get_boolean(
                    $crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?,
                    $crate::ffi::slice_mut(values, nValues, "values")?,
                )
            };
        fmi3SetFloat64(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                       values: *const fmi3Float64, nValues: usize)
            in WRITABLE => |inst| {
                inst.check_values(nValueReferences, nValues)?;
                inst.set_real(
                    $crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?,
                    $crate::ffi::slice(values, nValues, "values")?,
                )
            };
        fmi3SetInt32(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                     values: *const fmi3Int32, nValues: usize)
            in WRITABLE => |inst| {
                inst.check_values(nValueReferences, nValues)?;
                inst.set_integer(
                    $crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?,
                    $crate::ffi::slice(values, nValues, "values")?,
                )
            };
        fmi3SetBoolean(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                       values: *const fmi3Boolean, nValues: usize)
            in WRITABLE => |inst| {
                inst.check_values(nValueReferences, nValues)?;
                inst.set_boolean(
                    $crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?,
                    $crate::ffi::slice(values, nValues, "values")?,
                )
            };

        // ----- types no variable of this layer has: refused by value reference -------------
        fmi3GetFloat32(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float32, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Float32");
        fmi3GetInt8(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int8, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Int8");
        fmi3GetUInt8(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt8, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt8");
        fmi3GetInt16(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int16, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Int16");
        fmi3GetUInt16(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt16, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt16");
        fmi3GetUInt32(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt32, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt32");
        fmi3GetInt64(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int64, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Int64");
        fmi3GetUInt64(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt64, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt64");
        fmi3GetString(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3String, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "String");
        fmi3GetBinary(valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize,
                      values: *mut fmi3Binary, nValues: usize)
            in READABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Binary");
        fmi3SetFloat32(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float32, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Float32");
        fmi3SetInt8(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int8, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Int8");
        fmi3SetUInt8(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt8, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt8");
        fmi3SetInt16(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int16, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Int16");
        fmi3SetUInt16(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt16, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt16");
        fmi3SetUInt32(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt32, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt32");
        fmi3SetInt64(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int64, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Int64");
        fmi3SetUInt64(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt64, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "UInt64");
        fmi3SetString(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3String, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "String");
        fmi3SetBinary(valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize,
                      values: *const fmi3Binary, nValues: usize)
            in WRITABLE => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Binary");

        // ----- dependencies: the static ModelStructure is complete --------------------------
        fmi3GetNumberOfVariableDependencies(valueReference: fmi3ValueReference, nDependencies: *mut usize)
            in UNSUPPORTED => |inst| $crate::status::capability(false, "providesPerElementDependencies = false (ModelStructure lists the dependencies)");
        fmi3GetVariableDependencies(dependent: fmi3ValueReference, elementIndicesOfDependent: *mut usize,
                                    independents: *mut fmi3ValueReference, elementIndicesOfIndependents: *mut usize,
                                    dependencyKinds: *mut fmi3DependencyKind, nDependencies: usize)
            in UNSUPPORTED => |inst| $crate::status::capability(false, "providesPerElementDependencies = false (ModelStructure lists the dependencies)");

        // ----- FMU states ------------------------------------------------------------------
        fmi3GetFMUState(FMUState: *mut fmi3FMUState) in ALL_BUT_FATAL => |inst| {
            $crate::ffi::not_null(FMUState, "FMUState")?;
            let existing = *FMUState;
            let handle = inst.get_fmu_state((!existing.is_null()).then(|| existing.addr()))?;
            $crate::ffi::write(FMUState, ::std::ptr::without_provenance_mut(handle), "FMUState")
        };
        fmi3SetFMUState(FMUState: fmi3FMUState) in ALL_BUT_FATAL => |inst| inst.set_fmu_state(FMUState.addr());
        fmi3FreeFMUState(FMUState: *mut fmi3FMUState) in ALL_BUT_FATAL => |inst| {
            if FMUState.is_null() || (*FMUState).is_null() {
                return Ok(()); // nothing to free
            }
            inst.free_fmu_state((*FMUState).addr())?;
            $crate::ffi::write(FMUState, ::std::ptr::null_mut(), "FMUState")
        };
        fmi3SerializedFMUStateSize(FMUState: fmi3FMUState, size: *mut usize) in ALL_BUT_FATAL => |inst| {
            let bytes = inst.serialize_fmu_state(FMUState.addr())?;
            $crate::ffi::write(size, bytes.len(), "size")
        };
        fmi3SerializeFMUState(FMUState: fmi3FMUState, serializedState: *mut fmi3Byte, size: usize)
            in ALL_BUT_FATAL => |inst| {
                let bytes = inst.serialize_fmu_state(FMUState.addr())?;
                if size < bytes.len() {
                    return Err($crate::status::FmiError::refused(format!(
                        "size = {size} is smaller than fmi3SerializedFMUStateSize = {}",
                        bytes.len()
                    )));
                }
                let out = $crate::ffi::slice_mut(serializedState, bytes.len(), "serializedState")?;
                out.copy_from_slice(&bytes);
                Ok(())
            };
        fmi3DeserializeFMUState(serializedState: *const fmi3Byte, size: usize, FMUState: *mut fmi3FMUState)
            in ALL_BUT_FATAL => |inst| {
                $crate::ffi::not_null(FMUState, "FMUState")?;
                let bytes = $crate::ffi::slice(serializedState, size, "serializedState")?;
                let handle = inst.deserialize_fmu_state(bytes)?;
                $crate::ffi::write(FMUState, ::std::ptr::without_provenance_mut(handle), "FMUState")
            };

        // ----- partial derivatives, configuration, clocks: not offered ----------------------
        fmi3GetDirectionalDerivative(unknowns: *const fmi3ValueReference, nUnknowns: usize,
                                     knowns: *const fmi3ValueReference, nKnowns: usize,
                                     seed: *const fmi3Float64, nSeed: usize,
                                     sensitivity: *mut fmi3Float64, nSensitivity: usize)
            in PARTIAL_DERIVATIVES => |inst| $crate::status::capability(false, "providesDirectionalDerivatives = false");
        fmi3GetAdjointDerivative(unknowns: *const fmi3ValueReference, nUnknowns: usize,
                                 knowns: *const fmi3ValueReference, nKnowns: usize,
                                 seed: *const fmi3Float64, nSeed: usize,
                                 sensitivity: *mut fmi3Float64, nSensitivity: usize)
            in PARTIAL_DERIVATIVES => |inst| $crate::status::capability(false, "providesAdjointDerivatives = false");
        fmi3EnterConfigurationMode() in UNSUPPORTED
            => |inst| $crate::status::capability(false, "structural parameters (this FMU has none)");
        fmi3ExitConfigurationMode() in UNSUPPORTED
            => |inst| $crate::status::capability(false, "structural parameters (this FMU has none)");
        fmi3GetClock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Clock)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3SetClock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Clock)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3GetIntervalDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                               intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3GetIntervalFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                                counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3GetShiftDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3GetShiftFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                             counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3SetIntervalDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3SetIntervalFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                                counters: *const fmi3UInt64, resolutions: *const fmi3UInt64)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3SetShiftDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3SetShiftFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                             counters: *const fmi3UInt64, resolutions: *const fmi3UInt64)
            in UNSUPPORTED => |inst| inst.refuse_type($crate::ffi::slice(valueReferences, nValueReferences, "valueReferences")?, "Clock");
        fmi3EvaluateDiscreteStates() in UNSUPPORTED
            => |inst| $crate::status::capability(false, "providesEvaluateDiscreteStates = false");
        fmi3ActivateModelPartition(clockReference: fmi3ValueReference, activationTime: fmi3Float64) in UNSUPPORTED
            => |inst| $crate::status::capability(false, "Scheduled Execution (this FMU offers Co-Simulation and Model Exchange)");

        // ----- model exchange ----------------------------------------------------------------
        fmi3UpdateDiscreteStates(discreteStatesNeedUpdate: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean,
                                 nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
                                 valuesOfContinuousStatesChanged: *mut fmi3Boolean,
                                 nextEventTimeDefined: *mut fmi3Boolean, nextEventTime: *mut fmi3Float64)
            in EVENT_MODE => |inst| {
                let flags = [
                    (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
                    (terminateSimulation, "terminateSimulation"),
                    (nominalsOfContinuousStatesChanged, "nominalsOfContinuousStatesChanged"),
                    (valuesOfContinuousStatesChanged, "valuesOfContinuousStatesChanged"),
                    (nextEventTimeDefined, "nextEventTimeDefined"),
                ];
                for (p, what) in flags {
                    $crate::ffi::not_null(p, what)?;
                }
                $crate::ffi::not_null(nextEventTime, "nextEventTime")?;
                let info = inst.update_discrete_states()?;
                for (p, what) in flags {
                    $crate::ffi::write(p, false, what)?;
                }
                $crate::ffi::write(nextEventTimeDefined, info.next_event_time.is_some(), "nextEventTimeDefined")?;
                $crate::ffi::write(nextEventTime, info.next_event_time.unwrap_or(0.0), "nextEventTime")
            };
        fmi3EnterContinuousTimeMode() in EVENT_MODE => |inst| inst.enter_continuous_time_mode();
        fmi3CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
                                    enterEventMode: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean)
            in CONTINUOUS_TIME_MODE => |inst| {
                $crate::ffi::not_null(enterEventMode, "enterEventMode")?;
                $crate::ffi::not_null(terminateSimulation, "terminateSimulation")?;
                inst.completed_integrator_step()?;
                $crate::ffi::write(enterEventMode, false, "enterEventMode")?;
                $crate::ffi::write(terminateSimulation, false, "terminateSimulation")
            };
        fmi3SetTime(time: fmi3Float64) in EVENT_OR_CONTINUOUS => |inst| inst.set_time(time);
        fmi3SetContinuousStates(continuousStates: *const fmi3Float64, nContinuousStates: usize)
            in CONTINUOUS_TIME_MODE
            => |inst| inst.set_continuous_states($crate::ffi::slice(continuousStates, nContinuousStates, "continuousStates")?);
        fmi3GetContinuousStateDerivatives(derivatives: *mut fmi3Float64, nContinuousStates: usize)
            in ME_EVALUATION
            => |inst| inst.get_derivatives($crate::ffi::slice_mut(derivatives, nContinuousStates, "derivatives")?);
        fmi3GetEventIndicators(eventIndicators: *mut fmi3Float64, nEventIndicators: usize)
            in ME_EVALUATION
            => |inst| inst.get_event_indicators($crate::ffi::slice_mut(eventIndicators, nEventIndicators, "eventIndicators")?);
        fmi3GetContinuousStates(continuousStates: *mut fmi3Float64, nContinuousStates: usize)
            in ME_EVALUATION
            => |inst| inst.get_continuous_states($crate::ffi::slice_mut(continuousStates, nContinuousStates, "continuousStates")?);
        fmi3GetNominalsOfContinuousStates(nominals: *mut fmi3Float64, nContinuousStates: usize)
            in ME_EVALUATION
            => |inst| inst.get_nominals($crate::ffi::slice_mut(nominals, nContinuousStates, "nominals")?);
        fmi3GetNumberOfEventIndicators(nEventIndicators: *mut usize) in ME_ANY
            => |inst| $crate::ffi::write(nEventIndicators, inst.indicator_count(), "nEventIndicators");
        fmi3GetNumberOfContinuousStates(nContinuousStates: *mut usize) in ME_ANY
            => |inst| $crate::ffi::write(nContinuousStates, inst.state_count(), "nContinuousStates");

        // ----- co-simulation ---------------------------------------------------------------
        fmi3EnterStepMode() in ENTER_STEP_MODE => |inst| $crate::status::capability(
            false,
            "hasEventMode = false (an instance is in Step Mode right after fmi3ExitInitializationMode)",
        );
        fmi3GetOutputDerivatives(valueReferences: *const fmi3ValueReference, nValueReferences: usize,
                                 orders: *const fmi3Int32, values: *mut fmi3Float64, nValues: usize)
            in OUTPUT_DERIVATIVES => |inst| $crate::status::capability(
                $crate::CO_SIMULATION.max_output_derivative_order > 0,
                "maxOutputDerivativeOrder = 0",
            );
        fmi3DoStep(currentCommunicationPoint: fmi3Float64, communicationStepSize: fmi3Float64,
                   noSetFMUStatePriorToCurrentPoint: fmi3Boolean, eventHandlingNeeded: *mut fmi3Boolean,
                   terminateSimulation: *mut fmi3Boolean, earlyReturn: *mut fmi3Boolean,
                   lastSuccessfulTime: *mut fmi3Float64)
            in STEP_MODE => |inst| {
                let flags = [
                    (eventHandlingNeeded, "eventHandlingNeeded"),
                    (terminateSimulation, "terminateSimulation"),
                    (earlyReturn, "earlyReturn"),
                ];
                for (p, what) in flags {
                    $crate::ffi::not_null(p, what)?;
                }
                $crate::ffi::not_null(lastSuccessfulTime, "lastSuccessfulTime")?;
                let result = inst.do_step(currentCommunicationPoint, communicationStepSize);
                for (p, what) in flags {
                    $crate::ffi::write(p, false, what)?;
                }
                $crate::ffi::write(lastSuccessfulTime, inst.last_successful_time(), "lastSuccessfulTime")?;
                result
            };
        }
    };
}
