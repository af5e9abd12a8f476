//! # iwmsim-fmu
//!
//! The FMI 2.0 Co-Simulation C ABI of the iwmsim corner: every common and Co-Simulation function
//! of the standard, exported under its standard name, each a translation between C arguments and
//! [`iwmsim::fmu::Slave`], where the logic lives (state machine, checks, the step grid, FMU
//! states, logging). `iwmsim fmu` packs this library as `binaries/linux64/iwmsim_corner.so`.
//!
//! Every entry point runs inside [`std::panic::catch_unwind`]: a panic never crosses the C
//! boundary; it becomes `fmi2Error` with its message logged, and the instance refuses every
//! later call but `fmi2FreeInstance`.
//!
//! A registry holds every live instance and FMU state this library made. A call on an instance
//! that is not live (freed, or never made here) returns `fmi2Error` without touching it; a
//! second `fmi2FreeInstance` is a no-op (the function returns nothing to report with). An FMU
//! state that is not live (freed, or another library's) is refused with `fmi2Error`, logged;
//! freeing an instance frees its states. So a double free, a call after free and a stale or
//! foreign state never abort the importer.
//!
//! The functions are `unsafe`: their contracts (valid pointers and array lengths from the
//! importer) are those of the FMI 2.0 standard.
#![allow(non_snake_case)] // the FMI function names
#![allow(clippy::missing_safety_doc)] // the safety contract of every function is the FMI 2.0 standard's

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use iwmsim::fmu::{BaseType, Category, Slave, StepStatus, Value, resource_path};

mod registry;
use registry::{live_state, register, register_state, registry};

/// `fmi2Component`.
pub type Component = *mut c_void;
/// `fmi2Status`.
pub type Status = c_int;
/// `fmi2OK`.
pub const OK: Status = 0;
/// `fmi2Warning`.
pub const WARNING: Status = 1;
/// `fmi2Discard`.
pub const DISCARD: Status = 2;
/// `fmi2Error`.
pub const ERROR: Status = 3;
/// `fmi2CoSimulation`.
const CO_SIMULATION: c_int = 1;
/// `fmi2LastSuccessfulTime`.
const LAST_SUCCESSFUL_TIME: c_int = 2;
/// `fmi2Terminated`.
const TERMINATED: c_int = 3;

/// `fmi2CallbackLogger`.
pub type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct CallbackFunctions {
    /// `logger`.
    pub logger: Option<Logger>,
    /// `allocateMemory` (not used: `canNotUseMemoryManagementFunctions` is true).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (not used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (not used: the FMU does not run asynchronously).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    /// `componentEnvironment`.
    pub component_environment: *mut c_void,
}

/// One instance: its name, the library's instance, the importer's callbacks.
#[derive(Debug)]
struct Instance {
    name: CString,
    slave: Slave,
    callbacks: Option<CallbackFunctions>,
    /// The strings of the last `fmi2GetString`, alive until the next call.
    strings: Vec<CString>,
    /// A panic was caught: the instance's state is not trusted any more.
    poisoned: bool,
    /// The last message logged with an error status (also for importers without a logger).
    last_error: Option<String>,
}

fn status_of(category: Category) -> Status {
    match category {
        Category::Warning => WARNING,
        Category::Discard => DISCARD,
        Category::Error => ERROR,
        Category::Events | Category::Calls | Category::All => OK,
    }
}

/// Sends one message to the importer's logger.
fn emit(callbacks: Option<&CallbackFunctions>, name: &CStr, category: Category, message: &str) {
    let Some(cb) = callbacks else { return };
    let Some(logger) = cb.logger else { return };
    let category_name = CString::new(category.name()).unwrap_or_default();
    // The message is the format string, its `%` doubled: a logger that formats (printf-style, as
    // the standard's type suggests) prints the text, and one that does not still gets it whole.
    let text = CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
    // SAFETY: the logger is the importer's, called as the standard defines it, with a format
    // that has no conversion left.
    unsafe { logger(cb.component_environment, name.as_ptr(), status_of(category), category_name.as_ptr(), text.as_ptr()) };
}

impl Instance {
    fn log(&mut self, category: Category, message: &str) {
        if category == Category::Error {
            self.last_error = Some(message.to_string());
        }
        emit(self.callbacks.as_ref(), &self.name, category, message);
    }

    fn flush_log(&mut self) {
        for e in self.slave.take_log() {
            self.log(e.category, &e.message);
        }
    }
}

/// The panic's message.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}

/// Runs `f` on the instance `c` with every error and panic turned into a logged `fmi2Error`.
fn with_instance(c: Component, call: &str, f: impl FnOnce(&mut Instance) -> iwmsim::Result<Status>) -> Status {
    if c.is_null() || !registry().instances.contains(&(c as usize)) {
        return ERROR;
    }
    let ptr = c.cast::<Instance>();
    // SAFETY: `c` is live: a pointer fmi2Instantiate returned and fmi2FreeInstance has not
    // freed; the standard forbids concurrent calls on one instance.
    let inst = unsafe { &mut *ptr };
    if inst.poisoned {
        inst.log(Category::Error, &format!("{call}: the instance is unusable after an internal error; free it"));
        return ERROR;
    }
    inst.slave.log(Category::Calls, call);
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *inst)));
    // SAFETY: as above; the closure's borrow has ended.
    let inst = unsafe { &mut *ptr };
    match result {
        Ok(Ok(status)) => {
            inst.flush_log();
            status
        }
        Ok(Err(e)) => {
            inst.flush_log();
            inst.log(Category::Error, &format!("{call}: {e}"));
            ERROR
        }
        Err(payload) => {
            inst.poisoned = true;
            let text = panic_text(payload.as_ref());
            inst.log(Category::Error, &format!("{call}: internal error in iwmsim (please report it): {text}"));
            ERROR
        }
    }
}

fn refuse(what: impl Into<String>) -> iwmsim::Error {
    iwmsim::Error::Input(what.into())
}

/// A C string argument.
unsafe fn text<'a>(s: *const c_char, what: &str) -> iwmsim::Result<&'a str> {
    if s.is_null() {
        return Err(refuse(format!("{what} is NULL")));
    }
    // SAFETY: a NUL-terminated string from the importer (the standard's contract).
    unsafe { CStr::from_ptr(s) }.to_str().map_err(|_| refuse(format!("{what} is not UTF-8")))
}

/// A C array argument of `n` elements.
unsafe fn array<'a, T>(p: *const T, n: usize, what: &str) -> iwmsim::Result<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(refuse(format!("{what} is NULL with {n} elements")));
    }
    // SAFETY: `n` elements from the importer (the standard's contract).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A C output array of `n` elements.
unsafe fn array_mut<'a, T>(p: *mut T, n: usize, what: &str) -> iwmsim::Result<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(refuse(format!("{what} is NULL with {n} elements")));
    }
    // SAFETY: `n` writable elements from the importer (the standard's contract).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Component {
    // SAFETY: the importer's callbacks, copied (the standard lets it free them afterwards).
    let callbacks = if functions.is_null() { None } else { Some(unsafe { *functions }) };
    let name = if instance_name.is_null() {
        CString::from(c"iwmsim")
    } else {
        // SAFETY: a NUL-terminated string from the importer.
        unsafe { CStr::from_ptr(instance_name) }.to_owned()
    };
    let build = || -> iwmsim::Result<Box<Instance>> {
        if fmu_type != CO_SIMULATION {
            return Err(refuse(format!("fmuType = {fmu_type}: this FMU is Co-Simulation only (fmi2CoSimulation = 1)")));
        }
        // SAFETY: strings from the importer.
        let (guid, location) = unsafe { (text(guid, "fmuGUID")?, text(resource_location, "fmuResourceLocation")?) };
        let file = resource_path(location)?.join("scenario.toml");
        let scenario = std::fs::read_to_string(&file).map_err(|e| {
            refuse(format!(
                "cannot read the FMU's scenario {}: {e} (is fmuResourceLocation the unpacked resources folder?)",
                file.display()
            ))
        })?;
        let mut slave = Slave::new(&scenario, Some(guid))?;
        slave.set_debug_logging(logging_on != 0, &[])?;
        Ok(Box::new(Instance { name: name.clone(), slave, callbacks, strings: Vec::new(), poisoned: false, last_error: None }))
    };
    match catch_unwind(AssertUnwindSafe(build)) {
        Ok(Ok(instance)) => register(instance),
        Ok(Err(e)) => {
            emit(callbacks.as_ref(), &name, Category::Error, &format!("fmi2Instantiate: {e}"));
            std::ptr::null_mut()
        }
        Err(payload) => {
            let text = panic_text(payload.as_ref());
            emit(
                callbacks.as_ref(),
                &name,
                Category::Error,
                &format!("fmi2Instantiate: internal error in iwmsim (please report it): {text}"),
            );
            std::ptr::null_mut()
        }
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    // Only a live instance is freed, once, with its states; anything else is a no-op.
    let states: Vec<usize> = {
        let mut r = registry();
        if c.is_null() || !r.instances.remove(&(c as usize)) {
            return;
        }
        let mine: Vec<usize> = r.states.iter().filter(|&(_, &owner)| owner == c as usize).map(|(&s, _)| s).collect();
        for s in &mine {
            r.states.remove(s);
        }
        mine
    };
    // SAFETY: the instance and its states were live and are now out of the registry, so they
    // are freed exactly once. Dropping cannot unwind into C: a panic in a destructor is caught.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        for s in states {
            drop(unsafe { Box::from_raw(s as *mut Slave) });
        }
        drop(unsafe { Box::from_raw(c.cast::<Instance>()) })
    }));
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(c: Component, logging_on: c_int, n: usize, categories: *const *const c_char) -> Status {
    with_instance(c, "fmi2SetDebugLogging", |inst| {
        // SAFETY: `n` strings from the importer.
        let names = unsafe { array(categories, n, "categories")? };
        let names: Vec<&str> = names.iter().map(|&s| unsafe { text(s, "a category") }).collect::<iwmsim::Result<_>>()?;
        inst.slave.set_debug_logging(logging_on != 0, &names)?;
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: c_int,
    _stop_time: f64,
) -> Status {
    with_instance(c, &format!("fmi2SetupExperiment(startTime = {start_time})"), |inst| {
        inst.slave.setup_experiment(start_time)?;
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    with_instance(c, "fmi2EnterInitializationMode", |inst| inst.slave.enter_initialization().map(|_| OK))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    with_instance(c, "fmi2ExitInitializationMode", |inst| inst.slave.exit_initialization().map(|_| OK))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    with_instance(c, "fmi2Terminate", |inst| inst.slave.terminate().map(|_| OK))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    with_instance(c, "fmi2Reset", |inst| {
        inst.slave.reset();
        Ok(OK)
    })
}

/// Reads `n` variables of type `base` into `out` through `put`.
unsafe fn get_values<T>(
    c: Component,
    call: &str,
    vr: *const c_uint,
    n: usize,
    out: *mut T,
    base: BaseType,
    mut put: impl FnMut(&mut Instance, Value) -> T,
) -> Status {
    with_instance(c, call, |inst| {
        // SAFETY: `n` references and `n` slots from the importer.
        let (vr, out) = unsafe { (array(vr, n, "vr")?, array_mut(out, n, "value")?) };
        for (r, slot) in vr.iter().zip(out.iter_mut()) {
            let value = inst.slave.get(*r, base)?;
            *slot = put(inst, value);
        }
        Ok(OK)
    })
}

/// Sets `n` variables from `values` through `take`.
unsafe fn set_values<T: Copy>(
    c: Component,
    call: &str,
    vr: *const c_uint,
    n: usize,
    values: *const T,
    take: impl Fn(T) -> iwmsim::Result<Value>,
) -> Status {
    with_instance(c, call, |inst| {
        // SAFETY: `n` references and `n` values from the importer.
        let (vr, values) = unsafe { (array(vr, n, "vr")?, array(values, n, "value")?) };
        for (r, v) in vr.iter().zip(values) {
            inst.slave.set(*r, take(*v)?)?;
        }
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(c: Component, vr: *const c_uint, n: usize, value: *mut f64) -> Status {
    // SAFETY: forwarded from the importer.
    unsafe { get_values(c, "fmi2GetReal", vr, n, value, BaseType::Real, |_, v| if let Value::Real(x) = v { x } else { f64::NAN }) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(c: Component, vr: *const c_uint, n: usize, value: *mut c_int) -> Status {
    // SAFETY: forwarded from the importer.
    unsafe { get_values(c, "fmi2GetInteger", vr, n, value, BaseType::Integer, |_, v| if let Value::Integer(i) = v { i } else { 0 }) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(c: Component, vr: *const c_uint, n: usize, value: *mut c_int) -> Status {
    // SAFETY: forwarded from the importer.
    unsafe { get_values(c, "fmi2GetBoolean", vr, n, value, BaseType::Boolean, |_, v| c_int::from(v == Value::Boolean(true))) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(c: Component, vr: *const c_uint, n: usize, value: *mut *const c_char) -> Status {
    with_instance(c, "fmi2GetString", |inst| {
        // SAFETY: `n` references and `n` slots from the importer.
        let (vr, out) = unsafe { (array(vr, n, "vr")?, array_mut(value, n, "value")?) };
        // The strings stay alive until the next fmi2GetString.
        inst.strings.clear();
        for r in vr {
            let s = match inst.slave.get(*r, BaseType::String)? {
                Value::String(s) => s,
                _ => String::new(),
            };
            inst.strings.push(CString::new(s.replace('\0', " ")).unwrap_or_default());
        }
        for (slot, s) in out.iter_mut().zip(&inst.strings) {
            *slot = s.as_ptr();
        }
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(c: Component, vr: *const c_uint, n: usize, value: *const f64) -> Status {
    // SAFETY: forwarded from the importer.
    unsafe { set_values(c, "fmi2SetReal", vr, n, value, |x| Ok(Value::Real(x))) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(c: Component, vr: *const c_uint, n: usize, value: *const c_int) -> Status {
    // SAFETY: forwarded from the importer.
    unsafe { set_values(c, "fmi2SetInteger", vr, n, value, |i| Ok(Value::Integer(i))) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(c: Component, vr: *const c_uint, n: usize, value: *const c_int) -> Status {
    // SAFETY: forwarded from the importer.
    unsafe { set_values(c, "fmi2SetBoolean", vr, n, value, |b| Ok(Value::Boolean(b != 0))) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(c: Component, vr: *const c_uint, n: usize, value: *const *const c_char) -> Status {
    // SAFETY: forwarded from the importer; each string is NUL-terminated.
    unsafe { set_values(c, "fmi2SetString", vr, n, value, |s| text(s, "a string value").map(|s| Value::String(s.to_string()))) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut *mut c_void) -> Status {
    with_instance(c, "fmi2GetFMUstate", |inst| {
        if state.is_null() {
            return Err(refuse("FMUstate is NULL"));
        }
        let snapshot = inst.slave.snapshot();
        // SAFETY: `state` is writable (the standard's contract); what it points at is checked.
        unsafe {
            if (*state).is_null() {
                *state = register_state(c, snapshot);
            } else {
                *live_state(*state)? = snapshot;
            }
        }
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: *mut c_void) -> Status {
    with_instance(c, "fmi2SetFMUstate", |inst| {
        let snapshot = live_state(state)?;
        inst.slave.restore(snapshot)?;
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut *mut c_void) -> Status {
    with_instance(c, "fmi2FreeFMUstate", |_| {
        // SAFETY: `state` is NULL or writable (the standard's contract); what it points at is
        // freed only if live, and leaves the registry first, so it is freed once.
        unsafe {
            if !state.is_null() && !(*state).is_null() {
                live_state(*state)?;
                registry().states.remove(&(*state as usize));
                drop(Box::from_raw((*state).cast::<Slave>()));
                *state = std::ptr::null_mut();
            }
        }
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Component, state: *mut c_void, size: *mut usize) -> Status {
    with_instance(c, "fmi2SerializedFMUstateSize", |_| {
        if size.is_null() {
            return Err(refuse("size is NULL"));
        }
        let len = live_state(state)?.serialize()?.len();
        // SAFETY: `size` is writable.
        unsafe { *size = len };
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: Component, state: *mut c_void, bytes: *mut c_char, size: usize) -> Status {
    with_instance(c, "fmi2SerializeFMUstate", |_| {
        let data = live_state(state)?.serialize()?;
        if data.len() > size {
            return Err(refuse(format!("the buffer holds {size} bytes; the state needs {} (fmi2SerializedFMUstateSize)", data.len())));
        }
        // SAFETY: `size` writable bytes from the importer.
        let out = unsafe { array_mut(bytes.cast::<u8>(), data.len(), "serializedState")? };
        out.copy_from_slice(&data);
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: Component, bytes: *const c_char, size: usize, state: *mut *mut c_void) -> Status {
    with_instance(c, "fmi2DeSerializeFMUstate", |inst| {
        if state.is_null() {
            return Err(refuse("FMUstate is NULL"));
        }
        // SAFETY: `size` bytes from the importer.
        let data = unsafe { array(bytes.cast::<u8>(), size, "serializedState")? };
        let restored = inst.slave.deserialize(data)?;
        // SAFETY: `state` is writable (the standard's contract); what it points at is checked.
        unsafe {
            if (*state).is_null() {
                *state = register_state(c, restored);
            } else {
                *live_state(*state)? = restored;
            }
        }
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    _unknowns: *const c_uint,
    _n_unknowns: usize,
    _knowns: *const c_uint,
    _n_knowns: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Status {
    with_instance(c, "fmi2GetDirectionalDerivative", |_| Err(refuse("not provided (providesDirectionalDerivative is false)")))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const c_uint,
    _n: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status {
    with_instance(c, "fmi2SetRealInputDerivatives", |_| {
        Err(refuse("not supported (canInterpolateInputs is false: inputs are held over each step)"))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const c_uint,
    _n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    with_instance(c, "fmi2GetRealOutputDerivatives", |_| Err(refuse("not supported (maxOutputDerivativeOrder is 0)")))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: Component, t: f64, h: f64, _no_set_prior: c_int) -> Status {
    with_instance(c, &format!("fmi2DoStep(currentCommunicationPoint = {t}, communicationStepSize = {h})"), |inst| {
        Ok(match inst.slave.do_step(t, h)? {
            StepStatus::Complete => OK,
            StepStatus::Ended(_) => DISCARD,
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    with_instance(c, "fmi2CancelStep", |_| {
        Err(refuse("not supported (canRunAsynchronuously is false: fmi2DoStep never returns fmi2Pending)"))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, _kind: c_int, _value: *mut Status) -> Status {
    with_instance(c, "fmi2GetStatus", |_| {
        Err(refuse("no status is available: fmi2DoStep never returns fmi2Pending (fmi2GetRealStatus and fmi2GetBooleanStatus are)"))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status {
    with_instance(c, "fmi2GetRealStatus", |inst| {
        if kind != LAST_SUCCESSFUL_TIME || value.is_null() {
            return Err(refuse(format!("status kind {kind}: only fmi2LastSuccessfulTime (2) is a real status")));
        }
        // SAFETY: a writable real from the importer.
        unsafe { *value = inst.slave.time() };
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Component, kind: c_int, _value: *mut c_int) -> Status {
    with_instance(c, "fmi2GetIntegerStatus", |_| Err(refuse(format!("status kind {kind}: there is no integer status"))))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut c_int) -> Status {
    with_instance(c, "fmi2GetBooleanStatus", |inst| {
        if kind != TERMINATED || value.is_null() {
            return Err(refuse(format!("status kind {kind}: only fmi2Terminated (3) is a boolean status")));
        }
        // SAFETY: a writable boolean from the importer.
        unsafe { *value = c_int::from(inst.slave.ended()) };
        Ok(OK)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: Component, kind: c_int, _value: *mut *const c_char) -> Status {
    with_instance(c, "fmi2GetStringStatus", |_| Err(refuse(format!("status kind {kind}: there is no string status"))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario_text() -> String {
        let resolved = iwmsim::scenario_file::resolve(&iwmsim::Source::Default, &[]).unwrap();
        iwmsim::scenario_file::to_toml(resolved.scenario()).unwrap()
    }

    /// An unpacked FMU's resources for test `tag`: its folder (with the default scenario), the
    /// GUID and the resource location to instantiate it with.
    fn unpacked(tag: &str) -> (std::path::PathBuf, CString, CString) {
        let dir = std::env::temp_dir().join(format!("iwmsim-fmu-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = scenario_text();
        std::fs::write(dir.join("scenario.toml"), &text).unwrap();
        let guid = CString::new(iwmsim::fmu::guid(&text)).unwrap();
        let location = CString::new(format!("file://{}", dir.display())).unwrap();
        (dir, guid, location)
    }

    fn last_error(c: Component) -> String {
        // SAFETY: a live instance of this test.
        unsafe { &*c.cast::<Instance>() }.last_error.clone().unwrap_or_default()
    }

    #[test]
    fn a_panic_becomes_an_error_and_poisons_the_instance() {
        let instance = Instance {
            name: CString::from(c"t"),
            slave: Slave::new(&scenario_text(), None).unwrap(),
            callbacks: None,
            strings: Vec::new(),
            poisoned: false,
            last_error: None,
        };
        let c = register(Box::new(instance));
        assert_eq!(with_instance(c, "fmi2DoStep", |_| panic!("boom")), ERROR);
        assert!(last_error(c).contains("fmi2DoStep: internal error") && last_error(c).contains("boom"), "{}", last_error(c));
        assert_eq!(with_instance(c, "fmi2GetReal", |_| Ok(OK)), ERROR, "a poisoned instance refuses every call");
        assert!(last_error(c).contains("unusable"));
        // SAFETY: the instance of this test, freed once.
        unsafe { fmi2FreeInstance(c) };
    }

    #[test]
    fn the_c_functions_instantiate_step_and_refuse() {
        let (dir, guid, location) = unpacked("test");
        // SAFETY: valid strings; no callbacks (the FMU then logs nothing).
        let c = unsafe { fmi2Instantiate(c"a".as_ptr(), CO_SIMULATION, guid.as_ptr(), location.as_ptr(), std::ptr::null(), 0, 0) };
        assert!(!c.is_null());
        // SAFETY: a live instance and arrays of the stated lengths.
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), OK);
            let slave = &(*c.cast::<Instance>()).slave;
            let v = slave.variables().by_name("v").unwrap().value_reference;
            let name = slave.variables().by_name("name").unwrap().value_reference;
            let mut out = [f64::NAN];
            assert_eq!(fmi2GetReal(c, [v].as_ptr(), 1, out.as_mut_ptr()), OK);
            assert!(out[0] > 10.0 && out[0] < 11.2, "{}", out[0]);
            let mut s = [std::ptr::null::<c_char>()];
            assert_eq!(fmi2GetString(c, [name].as_ptr(), 1, s.as_mut_ptr()), OK);
            assert_eq!(CStr::from_ptr(s[0]).to_str().unwrap(), "default");
            assert_eq!(fmi2DoStep(c, 1e-3, 1.234e-4, 1), ERROR);
            assert!(last_error(c).contains("whole multiple"), "{}", last_error(c));
            assert_eq!(fmi2GetReal(c, [9999].as_ptr(), 1, out.as_mut_ptr()), ERROR);
            assert!(last_error(c).contains("value reference 9999 is unknown"));
            let mut terminated = 0;
            assert_eq!(fmi2GetBooleanStatus(c, TERMINATED, &mut terminated), OK);
            assert_eq!(terminated, 0);
            fmi2FreeInstance(c);
            // The wrong GUID and a Model Exchange request are refused with NULL.
            let bad = fmi2Instantiate(c"b".as_ptr(), CO_SIMULATION, c"{x}".as_ptr(), location.as_ptr(), std::ptr::null(), 0, 0);
            assert!(bad.is_null());
            let me = fmi2Instantiate(c"b".as_ptr(), 0, guid.as_ptr(), location.as_ptr(), std::ptr::null(), 0, 0);
            assert!(me.is_null());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A double free, a call after free, and a stale or foreign FMU state are errors or no-ops,
    /// never an abort (each of them was a SIGABRT or worse before the registry).
    #[test]
    fn freed_instances_and_stale_or_foreign_states_are_refused() {
        let (dir, guid, location) = unpacked("registry");
        // SAFETY: valid strings and handles of this test; the stale and foreign ones are what is
        // being tested, and the registry keeps them from being touched.
        unsafe {
            let make = || fmi2Instantiate(c"r".as_ptr(), CO_SIMULATION, guid.as_ptr(), location.as_ptr(), std::ptr::null(), 0, 0);
            let c = make();
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
            let mut state: *mut c_void = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut state), OK);
            let stale = state;
            assert_eq!(fmi2FreeFMUstate(c, &mut state), OK);
            assert!(state.is_null());
            assert_eq!(fmi2SetFMUstate(c, stale), ERROR, "a freed state");
            assert!(last_error(c).contains("not a live state"), "{}", last_error(c));
            let mut again = stale;
            assert_eq!(fmi2FreeFMUstate(c, &mut again), ERROR, "a state freed twice");
            let mut size = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(c, stale, &mut size), ERROR);
            // A foreign pointer: memory this library never handed out as a state.
            let mut foreign = [0u8; 64];
            assert_eq!(fmi2SetFMUstate(c, foreign.as_mut_ptr().cast()), ERROR, "a foreign state");
            // A state outlives nothing: freeing the instance frees its states.
            let mut kept: *mut c_void = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut kept), OK);
            let other = make();
            assert_eq!(fmi2SetFMUstate(other, kept), OK, "another live instance's state restores");
            fmi2FreeInstance(c);
            assert_eq!(fmi2SetFMUstate(other, kept), ERROR, "freed with its instance");
            // Calls after free and a double free.
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), ERROR);
            let mut out = [0.0];
            assert_eq!(fmi2GetReal(c, [0].as_ptr(), 1, out.as_mut_ptr()), ERROR);
            fmi2FreeInstance(c);
            fmi2FreeInstance(foreign.as_mut_ptr().cast());
            fmi2FreeInstance(other);
            fmi2FreeInstance(other);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
