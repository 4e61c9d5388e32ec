//! The C ABI of RDW Playground's driven core (issue 27): one redirection session per handle,
//! fed the measured head pose each frame (`rdw_update`), answering with the world transform
//! and its change, the gains and the reset state. The header is `include/rdw.h`, generated
//! from this file by cbindgen (`tests/header.rs` fails when it is stale).
//!
//! The room frame is the room file's: x, z in metres, the yaw counter-clockwise from +x seen
//! from above (`rdw_core::sim::driven`). From Unity (left-handed, y up): x, z as they are and
//! yaw = pi/2 - `eulerAngles.y` in radians.
//!
//! The boundary: sessions are integer handles (a slot and a generation), so a freed or
//! unknown handle is `RDW_ERR_HANDLE`; a call on a session another thread is inside is
//! `RDW_ERR_BUSY` (never a wait); no panic crosses (`catch_unwind`: `RDW_ERR_PANIC`); null
//! and non-finite inputs are refused with a code; the message of the last error is kept per
//! thread (`rdw_last_error_message`).

use rdw_core::Error;
use rdw_core::sim::driven::{DecisionKind, Frame, HeadPose, ResetPhase, WorldTransform};
use rdw_core::sim::session::Session;
use std::cell::RefCell;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, Mutex, TryLockError};

pub mod person;
pub mod session;
#[cfg(test)]
mod tests;

/// The ABI's version: bumped on any change of a signature, a struct or a code's meaning.
pub const RDW_ABI_VERSION: u32 = 1;

/// Success.
pub const RDW_OK: i32 = 0;
/// A pointer argument was null.
pub const RDW_ERR_NULL: i32 = 1;
/// The session handle is unknown or was freed.
pub const RDW_ERR_HANDLE: i32 = 2;
/// Another call on the same session is running (on another thread).
pub const RDW_ERR_BUSY: i32 = 3;
/// An input is out of range: non-finite, time going back, a gap over 5 s, not UTF-8, ...
pub const RDW_ERR_INVALID: i32 = 4;
/// The room file does not parse or the room cannot be walked.
pub const RDW_ERR_ROOM: i32 = 5;
/// The controller spec names nothing registered.
pub const RDW_ERR_CONTROLLER: i32 = 6;
/// The ONNX policy does not load or has the wrong shape.
pub const RDW_ERR_POLICY: i32 = 7;
/// The output buffer is too small: `*needed` says how many bytes (with the NUL) it needs.
pub const RDW_ERR_BUFFER: i32 = 8;
/// The controller failed during an update (a policy gave NaN, ...).
pub const RDW_ERR_CONTROLLER_FAILED: i32 = 9;
/// A panic was caught; a session that panicked refuses further calls (free it).
pub const RDW_ERR_PANIC: i32 = 10;

/// No reset.
pub const RDW_RESET_NONE: i32 = 0;
/// A reset is called for at this frame: show the prompt.
pub const RDW_RESET_DUE: i32 = 1;
/// The person is turning toward `reset_target`.
pub const RDW_RESET_TURNING: i32 = 2;
/// The reset completed at this frame.
pub const RDW_RESET_DONE: i32 = 3;

/// No decision at this frame (decisions come every 0.1 s).
pub const RDW_DECISION_NONE: i32 = 0;
/// The gains of a walking step.
pub const RDW_DECISION_WALK: i32 = 1;
/// The gains and a turn in place's rotation gain.
pub const RDW_DECISION_TURN: i32 = 2;
/// A reset began.
pub const RDW_DECISION_RESET: i32 = 3;

/// A world transform: a physical point p (the tracking space) is seen at virtual
/// R(rotation) p + (x, z); a physical heading a is virtual a + rotation.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RdwTransform {
    /// Radians, counter-clockwise seen from above.
    pub rotation: f32,
    pub x: f32,
    pub z: f32,
}

/// What one update did.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RdwFrame {
    /// The update's time (s).
    pub t: f64,
    /// `RDW_DECISION_*`.
    pub decision: i32,
    /// `RDW_RESET_*`.
    pub reset: i32,
    /// The gains held after this update: translation, curvature (rad/m), rotation.
    pub translation_gain: f32,
    pub curvature_gain: f32,
    pub rotation_gain: f32,
    /// While a reset is due or turning: the physical heading to turn to (radians) and the
    /// signed turn still to go (positive counter-clockwise); NaN otherwise.
    pub reset_target: f32,
    pub reset_turn: f32,
    /// The change of the world transform since the last update, in the virtual (world)
    /// frame: rotate the tracking space by `delta_rotation` about the head's virtual position
    /// before this update (`delta_pivot_x`, `delta_pivot_z`), then translate it by
    /// (`delta_x`, `delta_z`). The Redirected Walking Toolkit's RedirectionManager and
    /// OpenRDW's `Resetter.InjectRotation` move the tracking space so.
    pub delta_rotation: f32,
    pub delta_pivot_x: f32,
    pub delta_pivot_z: f32,
    pub delta_x: f32,
    pub delta_z: f32,
    /// The world transform after this update.
    pub world: RdwTransform,
    /// The head's virtual pose after this update.
    pub virt_x: f32,
    pub virt_z: f32,
    pub virt_heading: f32,
}

/// The counters of a session.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RdwCounts {
    pub resets: u64,
    pub resets_wall: u64,
    pub resets_obstacle: u64,
    /// The head was already within the buffer (or off the floor).
    pub resets_inside: u64,
    /// Resets whose chosen heading was blocked, so T2F's was used.
    pub fallbacks: u64,
    pub walks: u64,
    pub turn_ticks: u64,
    pub physical_m: f64,
    pub virtual_m: f64,
    /// Updates logged so far.
    pub log_rows: u64,
}

/// A row of the session log: the input, and what an update did.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RdwLogRow {
    /// `RDW_LOG_UPDATE`, `RDW_LOG_RESYNC` or `RDW_LOG_TARGET`.
    pub event: i32,
    /// Nonzero for an update: `decision` .. `virt_heading` hold what it did.
    pub has_frame: i32,
    /// The input: the head pose (a target's x, z; NaN when it was cleared).
    pub t: f64,
    pub x: f32,
    pub z: f32,
    pub yaw: f32,
    pub decision: i32,
    pub reset: i32,
    pub translation_gain: f32,
    pub curvature_gain: f32,
    pub rotation_gain: f32,
    pub reset_target: f32,
    pub reset_turn: f32,
    pub world: RdwTransform,
    pub virt_x: f32,
    pub virt_z: f32,
    pub virt_heading: f32,
}

/// A pose update.
pub const RDW_LOG_UPDATE: i32 = 0;
/// A re-anchor (`rdw_resync`).
pub const RDW_LOG_RESYNC: i32 = 1;
/// A waypoint set or cleared (`rdw_set_target`).
pub const RDW_LOG_TARGET: i32 = 2;

/// Options of a new session; `rdw_options_default` fills the defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RdwOptions {
    /// Metres; negative: the room file's `reset_buffer`.
    pub reset_buffer: f32,
    /// A perceptual threshold set to clamp the gains into (`steinicke-2010`,
    /// `grechkin-2016`); NULL or "": none.
    pub thresholds: *const c_char,
    /// The seed of the virtual path's legs; used when `use_seed` is nonzero.
    pub seed: u64,
    pub use_seed: i32,
    /// The name the ONNX bytes go by in the controller spec (`rl:NAME`) and in the log, so
    /// `rdw replay-session` finds the same file; NULL: "policy.onnx".
    pub policy_name: *const c_char,
}

/// A session handle; 0 is never one.
pub type RdwSession = u64;

// ---- errors, kept per thread ----

thread_local! {
    static LAST_ERROR: RefCell<std::ffi::CString> = RefCell::new(std::ffi::CString::default());
}

fn set_error(msg: impl Into<String>) {
    let msg = msg.into().replace('\0', " ");
    LAST_ERROR.with(|e| *e.borrow_mut() = std::ffi::CString::new(msg).unwrap_or_default());
}

fn fail(code: i32, msg: impl Into<String>) -> i32 {
    set_error(msg);
    code
}

/// Runs `f` with no panic crossing the boundary; the error message stays for this thread.
fn guard(f: impl FnOnce() -> Result<(), (i32, String)>) -> i32 {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => {
            set_error("");
            RDW_OK
        }
        Ok(Err((code, msg))) => fail(code, msg),
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            fail(RDW_ERR_PANIC, format!("panic: {what}"))
        }
    }
}

// ---- handles: a slot and a generation ----

struct Slot {
    generation: u32,
    session: Option<Arc<Mutex<Session>>>,
}

static SLOTS: Mutex<Vec<Slot>> = Mutex::new(Vec::new());

fn slots() -> std::sync::MutexGuard<'static, Vec<Slot>> {
    // The table's lock is held only to look up or change a slot, never across a panic-prone
    // call; if it were poisoned its data is still consistent.
    SLOTS.lock().unwrap_or_else(|e| e.into_inner())
}

fn handle_of(slot: usize, generation: u32) -> RdwSession {
    ((generation as u64) << 32) | (slot as u64 + 1)
}

fn split(h: RdwSession) -> Option<(usize, u32)> {
    let low = (h & 0xffff_ffff) as usize;
    (low > 0).then(|| (low - 1, (h >> 32) as u32))
}

fn insert(s: Session) -> RdwSession {
    let mut t = slots();
    let s = Some(Arc::new(Mutex::new(s)));
    if let Some(i) = t.iter().position(|x| x.session.is_none()) {
        t[i].session = s;
        handle_of(i, t[i].generation)
    } else {
        t.push(Slot {
            generation: 1,
            session: s,
        });
        handle_of(t.len() - 1, 1)
    }
}

fn lookup(h: RdwSession) -> Result<Arc<Mutex<Session>>, (i32, String)> {
    let bad = || {
        (
            RDW_ERR_HANDLE,
            format!("session: {h:#x} is not a live session"),
        )
    };
    let (i, g) = split(h).ok_or_else(bad)?;
    let t = slots();
    match t.get(i) {
        Some(Slot {
            generation,
            session: Some(s),
        }) if *generation == g => Ok(s.clone()),
        _ => Err(bad()),
    }
}

/// Runs `f` on the session `h`, refusing a second caller instead of waiting.
fn with_session<T>(
    h: RdwSession,
    f: impl FnOnce(&mut Session) -> Result<T, (i32, String)>,
) -> Result<T, (i32, String)> {
    let s = lookup(h)?;
    let mut guard = match s.try_lock() {
        Ok(g) => g,
        Err(TryLockError::WouldBlock) => {
            return Err((
                RDW_ERR_BUSY,
                "session: another call on this session is running".into(),
            ));
        }
        Err(TryLockError::Poisoned(_)) => {
            return Err((
                RDW_ERR_PANIC,
                "session: a call on it panicked earlier; free it".into(),
            ));
        }
    };
    f(&mut guard)
}

fn core_error(e: Error) -> (i32, String) {
    let code = match e {
        Error::Part { .. } | Error::Trapped { .. } => RDW_ERR_CONTROLLER_FAILED,
        _ => RDW_ERR_INVALID,
    };
    (code, e.to_string())
}

unsafe fn text<'a>(p: *const c_char, field: &str) -> Result<&'a str, (i32, String)> {
    if p.is_null() {
        return Err((RDW_ERR_NULL, format!("{field}: null")));
    }
    // SAFETY: the caller passes a NUL-terminated string, as the header says.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|e| (RDW_ERR_INVALID, format!("{field}: not UTF-8 ({e})")))
}

unsafe fn opt_text<'a>(p: *const c_char, field: &str) -> Result<Option<&'a str>, (i32, String)> {
    if p.is_null() {
        return Ok(None);
    }
    // SAFETY: as `text`.
    let s = unsafe { text(p, field) }?;
    Ok((!s.is_empty()).then_some(s))
}

fn finite(values: &[(&str, f64)]) -> Result<(), (i32, String)> {
    match values.iter().find(|(_, v)| !v.is_finite()) {
        Some((name, v)) => Err((
            RDW_ERR_INVALID,
            format!("{name}: {v} is not a finite number"),
        )),
        None => Ok(()),
    }
}

/// Copies `s` with its NUL into `buf` (`cap` bytes), `*needed` set to the bytes it needs.
unsafe fn copy_out(
    s: &str,
    buf: *mut c_char,
    cap: usize,
    needed: *mut usize,
) -> Result<(), (i32, String)> {
    let n = s.len() + 1;
    if !needed.is_null() {
        // SAFETY: non-null, the caller's usize.
        unsafe { *needed = n };
    }
    if buf.is_null() || cap < n {
        return Err((
            RDW_ERR_BUFFER,
            format!("buf: {n} bytes needed, {cap} given"),
        ));
    }
    // SAFETY: `buf` holds `cap >= n` bytes, as the caller says.
    unsafe {
        std::ptr::copy_nonoverlapping(s.as_ptr(), buf as *mut u8, s.len());
        *buf.add(s.len()) = 0;
    }
    Ok(())
}

fn transform(w: WorldTransform) -> RdwTransform {
    RdwTransform {
        rotation: w.rotation,
        x: w.translation.x,
        z: w.translation.y,
    }
}

/// The frame as C sees it, with the change from the transform `before`: the pivot is where
/// the head (now at physical `head`) was seen before, so rotating about it and translating by
/// `delta` gives the transform after (`after(head) = pivot + delta`).
fn c_frame(f: &Frame, before: WorldTransform, head: glam::Vec2) -> RdwFrame {
    let pivot = before.apply(head);
    let delta = f.transform.apply(head) - pivot;
    RdwFrame {
        t: f.t,
        decision: match f.decision {
            None => RDW_DECISION_NONE,
            Some(DecisionKind::Walk) => RDW_DECISION_WALK,
            Some(DecisionKind::Turn) => RDW_DECISION_TURN,
            Some(DecisionKind::Reset) => RDW_DECISION_RESET,
        },
        reset: match f.reset {
            ResetPhase::None => RDW_RESET_NONE,
            ResetPhase::Due => RDW_RESET_DUE,
            ResetPhase::Turning => RDW_RESET_TURNING,
            ResetPhase::Done => RDW_RESET_DONE,
        },
        translation_gain: f.gains.translation,
        curvature_gain: f.gains.curvature,
        rotation_gain: f.gains.rotation,
        reset_target: f.reset_target.unwrap_or(f32::NAN),
        reset_turn: f.reset_turn.unwrap_or(f32::NAN),
        delta_rotation: rdw_core::geom::math::wrap_angle(f.transform.rotation - before.rotation),
        delta_pivot_x: pivot.x,
        delta_pivot_z: pivot.y,
        delta_x: delta.x,
        delta_z: delta.y,
        world: transform(f.transform),
        virt_x: f.virt_pos.x,
        virt_z: f.virt_pos.y,
        virt_heading: f.virt_heading,
    }
}

// ---- the ABI ----

/// The ABI version this library implements (`RDW_ABI_VERSION`): check it before any call.
#[unsafe(no_mangle)]
pub extern "C" fn rdw_abi_version() -> u32 {
    RDW_ABI_VERSION
}

/// The message of this thread's last failed call ("" after a success); valid until this
/// thread's next call.
#[unsafe(no_mangle)]
pub extern "C" fn rdw_last_error_message() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Fills `out` with the default options: the room file's buffer, no thresholds, the
/// scenario's seed, the policy named "policy.onnx".
///
/// # Safety
/// `out` is null or points to an `RdwOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rdw_options_default(out: *mut RdwOptions) -> i32 {
    if out.is_null() {
        return fail(RDW_ERR_NULL, "out: null");
    }
    // SAFETY: non-null, the caller's struct.
    unsafe {
        *out = RdwOptions {
            reset_buffer: -1.0,
            thresholds: std::ptr::null(),
            seed: 0,
            use_seed: 0,
            policy_name: std::ptr::null(),
        }
    };
    set_error("");
    RDW_OK
}

/// A new session in the room of `room_toml` (a room file: `reset_buffer`, `[room]`,
/// `[[obstacles.fixed]]`, any scenario key) run by `controller`: a registered controller or
/// preset name (`heuristic`, `arc`, `messinger-apf`, ...), or three parts
/// `translation,reset,curvature` (`rl:NAME` for the ONNX bytes); NULL or "" with ONNX bytes:
/// the model decides (a joint model whole, a part model in its slot of the heuristic).
/// `onnx` may be NULL (`onnx_len` 0); `options` may be NULL (the defaults). On success
/// `*out` is the handle.
///
/// # Safety
/// Strings are NUL-terminated; `onnx` holds `onnx_len` bytes; `out` points to a handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rdw_session_new(
    room_toml: *const c_char,
    controller: *const c_char,
    onnx: *const u8,
    onnx_len: usize,
    options: *const RdwOptions,
    out: *mut RdwSession,
) -> i32 {
    guard(|| {
        if out.is_null() {
            return Err((RDW_ERR_NULL, "out: null".into()));
        }
        // SAFETY: as the function's contract says.
        let room = unsafe { text(room_toml, "room_toml") }?;
        let controller = unsafe { opt_text(controller, "controller") }?.unwrap_or("");
        let policy = if onnx.is_null() {
            if onnx_len != 0 {
                return Err((RDW_ERR_NULL, format!("onnx: null with onnx_len {onnx_len}")));
            }
            None
        } else {
            // SAFETY: `onnx` holds `onnx_len` bytes.
            Some(unsafe { std::slice::from_raw_parts(onnx, onnx_len) }.to_vec())
        };
        let mut o = RdwOptions {
            reset_buffer: -1.0,
            thresholds: std::ptr::null(),
            seed: 0,
            use_seed: 0,
            policy_name: std::ptr::null(),
        };
        if !options.is_null() {
            // SAFETY: non-null, the caller's struct.
            o = unsafe { *options };
        }
        if o.reset_buffer.is_nan() {
            return Err((RDW_ERR_INVALID, "reset_buffer: NaN".into()));
        }
        let thresholds = unsafe { opt_text(o.thresholds, "thresholds") }?;
        let policy_name =
            unsafe { opt_text(o.policy_name, "policy_name") }?.unwrap_or("policy.onnx");
        let b = session::Build {
            room,
            controller,
            policy,
            policy_name,
            reset_buffer: (o.reset_buffer >= 0.0).then_some(o.reset_buffer),
            thresholds,
            seed: (o.use_seed != 0).then_some(o.seed),
        };
        let s = session::build(&b).map_err(|e| match e {
            session::BuildError::Room(e) => (RDW_ERR_ROOM, e.to_string()),
            session::BuildError::Controller(e) => (RDW_ERR_CONTROLLER, e.to_string()),
            session::BuildError::Policy(e) => (RDW_ERR_POLICY, e.to_string()),
            session::BuildError::Invalid(e) => (RDW_ERR_INVALID, e.to_string()),
        })?;
        // SAFETY: non-null, the caller's handle.
        unsafe { *out = insert(s) };
        Ok(())
    })
}

/// Frees a session; its handle (and any copy) is `RDW_ERR_HANDLE` from now on. A call
/// running on another thread finishes on the session first.
#[unsafe(no_mangle)]
pub extern "C" fn rdw_session_free(session: RdwSession) -> i32 {
    guard(|| {
        let bad = || {
            (
                RDW_ERR_HANDLE,
                format!("session: {session:#x} is not a live session"),
            )
        };
        let (i, g) = split(session).ok_or_else(bad)?;
        let mut t = slots();
        match t.get_mut(i) {
            Some(s) if s.generation == g && s.session.is_some() => {
                s.session = None;
                s.generation = s.generation.wrapping_add(1).max(1);
                Ok(())
            }
            _ => Err(bad()),
        }
    })
}

/// One measured head pose: time `t` (s, never decreasing, at most 5 s after the last),
/// position (`x`, `z`, m) and `yaw` (radians) in the room frame. Fills `out`.
///
/// # Safety
/// `out` points to an `RdwFrame`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rdw_update(
    session: RdwSession,
    t: f64,
    x: f32,
    z: f32,
    yaw: f32,
    out: *mut RdwFrame,
) -> i32 {
    guard(|| {
        if out.is_null() {
            return Err((RDW_ERR_NULL, "out: null".into()));
        }
        finite(&[
            ("t", t),
            ("x", x as f64),
            ("z", z as f64),
            ("yaw", yaw as f64),
        ])?;
        let f = with_session(session, |s| {
            let before = s.driven.transform();
            let f = s.update(HeadPose::new(t, x, z, yaw)).map_err(core_error)?;
            Ok(c_frame(&f, before, glam::Vec2::new(x, z)))
        })?;
        // SAFETY: non-null, the caller's struct.
        unsafe { *out = f };
        Ok(())
    })
}

/// Re-anchors after a pause (the headset taken off, tracking lost, a recenter) without
/// applying the motion since the last update: the world transform takes up the jump.
#[unsafe(no_mangle)]
pub extern "C" fn rdw_resync(session: RdwSession, t: f64, x: f32, z: f32, yaw: f32) -> i32 {
    guard(|| {
        finite(&[
            ("t", t),
            ("x", x as f64),
            ("z", z as f64),
            ("yaw", yaw as f64),
        ])?;
        with_session(session, |s| {
            s.resync(HeadPose::new(t, x, z, yaw)).map_err(core_error)
        })
    })
}

/// The app's next waypoint (virtual x, z) when `has_target` is nonzero; else clears it.
#[unsafe(no_mangle)]
pub extern "C" fn rdw_set_target(session: RdwSession, has_target: i32, x: f32, z: f32) -> i32 {
    guard(|| {
        let target = if has_target != 0 {
            finite(&[("x", x as f64), ("z", z as f64)])?;
            Some(glam::Vec2::new(x, z))
        } else {
            None
        };
        with_session(session, |s| s.set_target(target).map_err(core_error))
    })
}

/// The world transform now (identity before the first update).
///
/// # Safety
/// `out` points to an `RdwTransform`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rdw_world_transform(session: RdwSession, out: *mut RdwTransform) -> i32 {
    guard(|| {
        if out.is_null() {
            return Err((RDW_ERR_NULL, "out: null".into()));
        }
        let w = with_session(session, |s| Ok(transform(s.driven.transform())))?;
        // SAFETY: non-null, the caller's struct.
        unsafe { *out = w };
        Ok(())
    })
}

/// The counters: resets by cause, decisions, distances, log rows.
///
/// # Safety
/// `out` points to an `RdwCounts`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rdw_counts(session: RdwSession, out: *mut RdwCounts) -> i32 {
    guard(|| {
        if out.is_null() {
            return Err((RDW_ERR_NULL, "out: null".into()));
        }
        let c = with_session(session, |s| {
            let c = s.driven.counts();
            Ok(RdwCounts {
                resets: c.resets,
                resets_wall: c.resets_wall,
                resets_obstacle: c.resets_obstacle,
                resets_inside: c.resets_inside,
                fallbacks: c.fallbacks,
                walks: c.walks,
                turn_ticks: c.turn_ticks,
                physical_m: c.physical_m,
                virtual_m: c.virtual_m,
                log_rows: s.log().len() as u64,
            })
        })?;
        // SAFETY: non-null, the caller's struct.
        unsafe { *out = c };
        Ok(())
    })
}

/// Row `index` (0-based; `RdwCounts::log_rows` rows are kept) of the session log.
///
/// # Safety
/// `out` points to an `RdwLogRow`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rdw_session_log_row(
    session: RdwSession,
    index: u64,
    out: *mut RdwLogRow,
) -> i32 {
    guard(|| {
        if out.is_null() {
            return Err((RDW_ERR_NULL, "out: null".into()));
        }
        let row = with_session(session, |s| {
            let n = s.log().len();
            let r = usize::try_from(index)
                .ok()
                .and_then(|i| s.log().get(i))
                .ok_or_else(|| {
                    (
                        RDW_ERR_INVALID,
                        format!("index: {index}, the log has {n} rows"),
                    )
                })?;
            use rdw_core::sim::session::LogEvent;
            let mut out = RdwLogRow {
                event: match r.event {
                    LogEvent::Update => RDW_LOG_UPDATE,
                    LogEvent::Resync => RDW_LOG_RESYNC,
                    LogEvent::Target => RDW_LOG_TARGET,
                },
                t: r.t,
                x: r.x,
                z: r.z,
                yaw: r.yaw,
                ..RdwLogRow::default()
            };
            if let Some(f) = &r.frame {
                // The deltas are not kept in the log: the frame's other fields are.
                let c = c_frame(f, f.transform, glam::Vec2::new(r.x, r.z));
                out.has_frame = 1;
                out.decision = c.decision;
                out.reset = c.reset;
                out.translation_gain = c.translation_gain;
                out.curvature_gain = c.curvature_gain;
                out.rotation_gain = c.rotation_gain;
                out.reset_target = c.reset_target;
                out.reset_turn = c.reset_turn;
                out.world = c.world;
                out.virt_x = c.virt_x;
                out.virt_z = c.virt_z;
                out.virt_heading = c.virt_heading;
            }
            Ok(out)
        })?;
        // SAFETY: non-null, the caller's struct.
        unsafe { *out = row };
        Ok(())
    })
}

/// Stops (`on` = 0) or resumes keeping log rows (a long session that needs no replay).
#[unsafe(no_mangle)]
pub extern "C" fn rdw_set_logging(session: RdwSession, on: i32) -> i32 {
    guard(|| {
        with_session(session, |s| {
            s.set_logging(on != 0);
            Ok(())
        })
    })
}

/// The session log (`rdw-session/1`: the scenario, then every input and what each update
/// did; JSON when `json` is nonzero, else CSV), the file `rdw replay-session` checks. Writes
/// it with a NUL into `buf` (`cap` bytes); `*needed` (if not NULL) is set to the bytes it
/// takes, so a call with `buf` NULL asks the size (`RDW_ERR_BUFFER`).
///
/// # Safety
/// `buf` holds `cap` bytes or is NULL; `needed` is NULL or points to a `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rdw_session_log(
    session: RdwSession,
    json: i32,
    buf: *mut c_char,
    cap: usize,
    needed: *mut usize,
) -> i32 {
    guard(|| {
        let text = with_session(session, |s| s.log_text(json != 0).map_err(core_error))?;
        // SAFETY: as the function's contract says.
        unsafe { copy_out(&text, buf, cap, needed) }
    })
}
