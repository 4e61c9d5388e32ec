//! The extern functions called as a C caller would: a session walked by a head track and its
//! log replayed by the native core, the hostile calls of issue 27, two threads, the clamp.

use super::*;
use rdw_core::sim::session::{SessionLog, replay};
use std::ffi::CString;

/// The repository's root (the models and the head track are read from there).
pub(crate) fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn last() -> String {
    // SAFETY: the library's own NUL-terminated, thread-local message.
    unsafe { CStr::from_ptr(rdw_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

fn new(
    room: &str,
    controller: &str,
    onnx: Option<&[u8]>,
    o: Option<RdwOptions>,
) -> (i32, RdwSession) {
    let (room, controller) = (c(room), c(controller));
    let mut h = 0;
    let (p, n) = onnx.map_or((std::ptr::null(), 0), |b| (b.as_ptr(), b.len()));
    let o = o.map(Box::new);
    let op = o
        .as_deref()
        .map_or(std::ptr::null(), |o| o as *const RdwOptions);
    // SAFETY: valid strings, bytes and out pointer.
    let rc = unsafe { rdw_session_new(room.as_ptr(), controller.as_ptr(), p, n, op, &mut h) };
    (rc, h)
}

fn update(h: RdwSession, t: f64, x: f32, z: f32, yaw: f32) -> (i32, RdwFrame) {
    let mut f = RdwFrame::default();
    // SAFETY: a valid out pointer.
    let rc = unsafe { rdw_update(h, t, x, z, yaw, &mut f) };
    (rc, f)
}

fn log(h: RdwSession, json: bool) -> String {
    let mut needed = 0usize;
    // SAFETY: a NULL buffer asks the size.
    let rc = unsafe { rdw_session_log(h, json as i32, std::ptr::null_mut(), 0, &mut needed) };
    assert_eq!(rc, RDW_ERR_BUFFER);
    let mut buf = vec![0u8; needed];
    // SAFETY: `buf` holds `needed` bytes.
    let rc = unsafe {
        rdw_session_log(
            h,
            json as i32,
            buf.as_mut_ptr() as *mut c_char,
            needed,
            &mut needed,
        )
    };
    assert_eq!(rc, RDW_OK, "{}", last());
    buf.pop();
    String::from_utf8(buf).unwrap()
}

/// The simulated person (`person.rs`) walking `seconds` in session `h`.
pub(crate) fn drive(h: RdwSession, seconds: f64) -> (u64, Vec<RdwFrame>) {
    let mut p = crate::person::Person::default();
    let mut frames = Vec::new();
    let mut resets = 0;
    for _ in 0..(seconds * crate::person::HZ) as u64 {
        let (t, x, z, yaw) = p.pose();
        let (rc, f) = update(h, t, x, z, yaw);
        assert_eq!(rc, RDW_OK, "{}", last());
        frames.push(f);
        resets += (f.reset == RDW_RESET_DUE) as u64;
        let resetting = f.reset == RDW_RESET_DUE || f.reset == RDW_RESET_TURNING;
        p.react(resetting, f.reset_turn, f.world.rotation);
    }
    (resets, frames)
}

const SMALL_ROOM: &str = "reset_buffer = 0.3\n[room]\nshape = \"rect\"\nwidth = 4.0\ndepth = 4.0\n";

fn replays(text: &str) -> usize {
    let log = SessionLog::parse(text).unwrap();
    let mut again = session::registry(None).session(&log.scenario).unwrap();
    replay(&mut again, &log)
        .unwrap()
        .unwrap_or_else(|m| panic!("{m}"))
}

#[test]
fn a_walked_session_replays_bit_for_bit_and_its_deltas_compose() {
    assert_eq!(rdw_abi_version(), RDW_ABI_VERSION);
    let (rc, h) = new(SMALL_ROOM, "heuristic", None, None);
    assert_eq!(rc, RDW_OK, "{}", last());
    let (resets, frames) = drive(h, 60.0);
    assert!(resets >= 3, "{resets} resets in a 4 m room");
    assert!(frames.iter().any(|f| f.curvature_gain != 0.0));
    // The deltas, applied about the pivot as Unity's RotateAround + Translate do, rebuild the
    // absolute transform.
    // In f64, so the check is of the deltas and not of a sum's rounding.
    let (mut rot, mut tx, mut tz) = (0.0f64, 0.0f64, 0.0f64);
    let (mut worst_r, mut worst_t) = (0.0f64, 0.0f64);
    for f in &frames {
        let (px, pz) = (f.delta_pivot_x as f64, f.delta_pivot_z as f64);
        let (s, c) = (f.delta_rotation as f64).sin_cos();
        let (dx, dz) = (tx - px, tz - pz);
        tx = px + c * dx - s * dz + f.delta_x as f64;
        tz = pz + s * dx + c * dz + f.delta_z as f64;
        rot += f.delta_rotation as f64;
        let dr = (rot - f.world.rotation as f64).rem_euclid(std::f64::consts::TAU);
        worst_r = worst_r.max(dr.min(std::f64::consts::TAU - dr));
        worst_t = worst_t.max((tx - f.world.x as f64).hypot(tz - f.world.z as f64));
    }
    assert!(
        worst_r < 1e-4 && worst_t < 1e-3,
        "the deltas drift: {worst_r} rad, {worst_t} m"
    );
    let mut counts = RdwCounts::default();
    // SAFETY: a valid out pointer.
    assert_eq!(unsafe { rdw_counts(h, &mut counts) }, RDW_OK);
    assert_eq!(counts.resets, resets);
    assert_eq!(counts.log_rows as usize, frames.len());
    assert!(counts.resets_wall + counts.resets_obstacle + counts.resets_inside == resets);
    let mut w = RdwTransform::default();
    // SAFETY: a valid out pointer.
    assert_eq!(unsafe { rdw_world_transform(h, &mut w) }, RDW_OK);
    assert_eq!(w, frames.last().unwrap().world);
    for json in [true, false] {
        assert_eq!(replays(&log(h, json)), frames.len());
    }
    // Rows read back one by one are the frames.
    for (i, f) in frames.iter().enumerate().step_by(97) {
        let mut r = RdwLogRow::default();
        // SAFETY: a valid out pointer.
        assert_eq!(unsafe { rdw_session_log_row(h, i as u64, &mut r) }, RDW_OK);
        assert_eq!((r.event, r.has_frame, r.t), (RDW_LOG_UPDATE, 1, f.t));
        assert_eq!(
            (r.translation_gain, r.curvature_gain, r.reset),
            (f.translation_gain, f.curvature_gain, f.reset)
        );
        assert_eq!(r.world, f.world);
    }
    let mut r = RdwLogRow::default();
    // SAFETY: a valid out pointer; then a null one.
    unsafe {
        assert_eq!(
            rdw_session_log_row(h, frames.len() as u64, &mut r),
            RDW_ERR_INVALID
        );
        assert!(last().starts_with("index: "), "{}", last());
        assert_eq!(
            rdw_session_log_row(h, 0, std::ptr::null_mut()),
            RDW_ERR_NULL
        );
    }
    // A changed gain in the log is found.
    let text = log(h, true);
    let mut l = SessionLog::parse(&text).unwrap();
    let r = l
        .rows
        .iter_mut()
        .rev()
        .find(|r| r.frame.is_some_and(|f| f.decision.is_some()))
        .unwrap();
    r.frame.as_mut().unwrap().gains.translation += 1e-3;
    let mut again = session::registry(None).session(&l.scenario).unwrap();
    assert!(replay(&mut again, &l).unwrap().is_err());
    assert_eq!(rdw_session_free(h), RDW_OK);
}

#[test]
fn hostile_calls_return_codes() {
    // A null session, unknown handles.
    for h in [0, 1, 0xdead_beef_0000_0001, u64::MAX] {
        assert_eq!(update(h, 0.0, 0.0, 0.0, 0.0).0, RDW_ERR_HANDLE);
        assert_eq!(rdw_session_free(h), RDW_ERR_HANDLE);
    }
    assert!(last().contains("not a live session"), "{}", last());
    // Null pointers.
    let mut h = 0;
    // SAFETY: null arguments are what is tested; the rest are valid.
    unsafe {
        assert_eq!(
            rdw_session_new(
                std::ptr::null(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                std::ptr::null(),
                &mut h
            ),
            RDW_ERR_NULL
        );
        let room = c("");
        assert_eq!(
            rdw_session_new(
                room.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut()
            ),
            RDW_ERR_NULL
        );
        assert_eq!(
            rdw_session_new(
                room.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                5,
                std::ptr::null(),
                &mut h
            ),
            RDW_ERR_NULL
        );
        assert_eq!(rdw_options_default(std::ptr::null_mut()), RDW_ERR_NULL);
    }
    // A malformed room file, and one that parses but cannot be walked.
    assert_eq!(
        new("[room\nwidth = ", "heuristic", None, None).0,
        RDW_ERR_ROOM
    );
    assert!(last().starts_with("room file"), "{}", last());
    assert_eq!(
        new("[room]\nwidth = -3.0\n", "heuristic", None, None).0,
        RDW_ERR_ROOM
    );
    assert!(last().contains("room.width"), "{}", last());
    assert_eq!(
        new("[room]\nwidht = 3.0\n", "heuristic", None, None).0,
        RDW_ERR_ROOM
    );
    // Controllers: unknown, wrong number of parts, a part in the wrong slot.
    assert_eq!(new("", "no-such", None, None).0, RDW_ERR_CONTROLLER);
    assert!(last().contains("no-such"), "{}", last());
    assert_eq!(new("", "ctg,t2f", None, None).0, RDW_ERR_CONTROLLER);
    assert_eq!(new("", "s2c,t2f,ctg", None, None).0, RDW_ERR_CONTROLLER);
    // ONNX: junk bytes, and a model of the wrong shape for the slot (a joint model as a part,
    // a curvature part as a whole controller).
    assert_eq!(new("", "", Some(&[0u8, 1, 2, 3]), None).0, RDW_ERR_POLICY);
    let joint = std::fs::read(root().join("models/rl-joint.onnx")).unwrap();
    assert_eq!(
        new("", "ctg,t2f,rl:policy.onnx", Some(&joint), None).0,
        RDW_ERR_POLICY
    );
    assert!(last().contains("curvature"), "{}", last());
    let part = std::fs::read(root().join("models/rl-curvature.onnx")).unwrap();
    assert_eq!(
        new("", "rl:policy.onnx", Some(&part), None).0,
        RDW_ERR_POLICY
    );
    assert_eq!(
        new("", "actg,rl:policy.onnx,s2c", Some(&part), None).0,
        RDW_ERR_POLICY
    );
    // Options: a NaN buffer, an unknown threshold set.
    let mut o = RdwOptions {
        reset_buffer: f32::NAN,
        thresholds: std::ptr::null(),
        seed: 0,
        use_seed: 0,
        policy_name: std::ptr::null(),
    };
    assert_eq!(new("", "heuristic", None, Some(o)).0, RDW_ERR_INVALID);
    let bad = c("nobody-2030");
    o.reset_buffer = -1.0;
    o.thresholds = bad.as_ptr();
    assert_eq!(new("", "heuristic", None, Some(o)).0, RDW_ERR_INVALID);
    assert!(last().contains("steinicke-2010"), "{}", last());
    // Poses: non-finite, time back, a huge jump, a position far off; each names its field.
    let (rc, h) = new("", "heuristic", None, None);
    assert_eq!(rc, RDW_OK);
    // SAFETY: a null out pointer is what is tested.
    assert_eq!(
        unsafe { rdw_update(h, 0.0, 0.0, 0.0, 0.0, std::ptr::null_mut()) },
        RDW_ERR_NULL
    );
    for (t, x, z, yaw, field) in [
        (f64::NAN, 0.0, 0.0, 0.0, "t"),
        (0.0, f32::INFINITY, 0.0, 0.0, "x"),
        (0.0, 0.0, f32::NAN, 0.0, "z"),
        (0.0, 0.0, 0.0, f32::NEG_INFINITY, "yaw"),
        (0.0, 1e6, 0.0, 0.0, "x"),
        (-1.0, 0.0, 0.0, 0.0, "t"),
    ] {
        assert_eq!(update(h, t, x, z, yaw).0, RDW_ERR_INVALID);
        assert!(
            last().starts_with(&format!("{field}: ")),
            "{field}: {}",
            last()
        );
    }
    assert_eq!(update(h, 1.0, 0.0, 0.0, 1.0).0, RDW_OK);
    assert_eq!(last(), "");
    assert_eq!(update(h, 0.5, 0.0, 0.0, 1.0).0, RDW_ERR_INVALID);
    assert_eq!(update(h, 1e6, 0.0, 0.0, 1.0).0, RDW_ERR_INVALID);
    assert!(last().contains("resync"), "{}", last());
    assert_eq!(rdw_resync(h, 1e6, 0.0, 0.0, 1.0), RDW_OK);
    assert_eq!(update(h, 1e6 + 0.1, 0.0, 0.1, 1.0).0, RDW_OK);
    assert_eq!(rdw_set_target(h, 1, f32::NAN, 0.0), RDW_ERR_INVALID);
    assert_eq!(rdw_set_target(h, 1, 3.0, 4.0), RDW_OK);
    assert_eq!(rdw_set_target(h, 0, f32::NAN, f32::NAN), RDW_OK);
    // The log buffer: too small, and a null `needed`.
    let mut small = [0 as c_char; 8];
    let mut needed = 0;
    // SAFETY: `small` holds 8 bytes.
    unsafe {
        assert_eq!(
            rdw_session_log(h, 1, small.as_mut_ptr(), 8, &mut needed),
            RDW_ERR_BUFFER
        );
        assert!(needed > 8);
        assert_eq!(
            rdw_session_log(h, 1, small.as_mut_ptr(), 8, std::ptr::null_mut()),
            RDW_ERR_BUFFER
        );
    }
    assert!(replays(&log(h, false)) >= 2);
    // A freed session used again, and a new session in its slot keeps the old handle dead.
    assert_eq!(rdw_session_free(h), RDW_OK);
    assert_eq!(update(h, 1e6 + 0.2, 0.0, 0.0, 1.0).0, RDW_ERR_HANDLE);
    assert_eq!(rdw_session_free(h), RDW_ERR_HANDLE);
    let (_, h2) = new("", "heuristic", None, None);
    assert_ne!(h, h2);
    assert_eq!(update(h, 0.0, 0.0, 0.0, 1.0).0, RDW_ERR_HANDLE);
    assert_eq!(update(h2, 0.0, 0.0, 0.0, 1.0).0, RDW_OK);
    // SAFETY: the null out pointers are what is tested.
    unsafe {
        assert_eq!(rdw_counts(h2, std::ptr::null_mut()), RDW_ERR_NULL);
        assert_eq!(rdw_world_transform(h2, std::ptr::null_mut()), RDW_ERR_NULL);
    }
    assert_eq!(rdw_session_free(h2), RDW_OK);
}

#[test]
fn a_second_caller_is_busy_and_threads_keep_their_own_errors() {
    let (rc, h) = new("", "heuristic", None, None);
    assert_eq!(rc, RDW_OK);
    // Held by "another call": a second one is refused at once, not kept waiting.
    let s = lookup(h).unwrap();
    let held = s.lock().unwrap();
    let other = std::thread::spawn(move || {
        let r = update(h, 0.0, 0.0, 0.0, 0.0).0;
        (r, last())
    })
    .join()
    .unwrap();
    assert_eq!(other.0, RDW_ERR_BUSY);
    assert!(other.1.contains("another call"), "{}", other.1);
    // This thread's message is its own.
    assert_eq!(update(0, 0.0, 0.0, 0.0, 0.0).0, RDW_ERR_HANDLE);
    assert!(last().contains("not a live session"));
    drop(held);
    // Two threads hammering one session: each call is done or busy, time never goes back
    // for the ones done, and no crash; two threads on their own sessions both finish.
    let threads: Vec<_> = (0..2)
        .map(|i| {
            std::thread::spawn(move || {
                let (mut ok, mut busy) = (0, 0);
                for k in 0..2_000 {
                    let t = k as f64 * 0.011;
                    match update(h, t, 0.0, (k as f32) * 1e-3, 1.5).0 {
                        RDW_OK => ok += 1,
                        RDW_ERR_BUSY => busy += 1,
                        RDW_ERR_INVALID => {} // the other thread went further in time
                        rc => panic!("thread {i}: {rc} {}", last()),
                    }
                }
                let (rc, own) = new(SMALL_ROOM, "heuristic", None, None);
                assert_eq!(rc, RDW_OK);
                let (resets, _) = drive(own, 20.0);
                assert_eq!(rdw_session_free(own), RDW_OK);
                (ok, busy, resets)
            })
        })
        .collect();
    let results: Vec<_> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    assert!(results.iter().map(|r| r.0).sum::<u32>() > 0, "{results:?}");
    assert_eq!(
        results[0].2, results[1].2,
        "the same track gives the same resets"
    );
    assert_eq!(rdw_session_free(h), RDW_OK);
}

#[test]
fn a_threshold_set_clamps_the_gains() {
    let name = c("steinicke-2010");
    let o = RdwOptions {
        reset_buffer: 0.3,
        thresholds: name.as_ptr(),
        seed: 0,
        use_seed: 0,
        policy_name: std::ptr::null(),
    };
    let (rc, h) = new(SMALL_ROOM, "heuristic", None, Some(o));
    assert_eq!(rc, RDW_OK, "{}", last());
    let (_, clamped) = drive(h, 30.0);
    let (_, free) = new(SMALL_ROOM, "heuristic", None, None);
    let (_, unclamped) = drive(free, 30.0);
    let t = rdw_core::sim::thresholds::STEINICKE_2010;
    let max = |fs: &[RdwFrame]| {
        fs.iter()
            .map(|f| f.curvature_gain.abs())
            .fold(0.0, f32::max)
    };
    assert!(max(&clamped) <= t.curvature() + 1e-7, "{}", max(&clamped));
    assert!(
        max(&unclamped) > t.curvature(),
        "S2C steers beyond 1/22 m unclamped"
    );
    assert!(
        clamped
            .iter()
            .all(|f| !t.translation_beyond(f.translation_gain))
    );
    // The clamp is the log's scenario's (`thresholds`): a replay from the log alone (what
    // `rdw replay-session` does) gives the same frames; without the clamp they differ.
    let log = SessionLog::parse(&log(h, true)).unwrap();
    assert_eq!(log.scenario.thresholds.as_deref(), Some("steinicke-2010"));
    let mut again = session::registry(None).session(&log.scenario).unwrap();
    assert_eq!(replay(&mut again, &log).unwrap(), Ok(clamped.len()));
    let unclamped_scenario = rdw_core::Scenario {
        thresholds: None,
        ..log.scenario.clone()
    };
    let mut plain = session::registry(None)
        .session(&unclamped_scenario)
        .unwrap();
    assert!(replay(&mut plain, &log).unwrap().is_err());
    rdw_session_free(h);
    rdw_session_free(free);
}

#[test]
fn a_policy_from_bytes_runs_as_its_part_and_replays_from_its_file() {
    // The log names the model by `policy_name`: a replay from the repository root reads it.
    let rel = "models/rl-curvature.onnx";
    let bytes = std::fs::read(root().join(rel)).unwrap();
    let name = c(&root().join(rel).to_string_lossy());
    let o = RdwOptions {
        reset_buffer: 0.3,
        thresholds: std::ptr::null(),
        seed: 7,
        use_seed: 1,
        policy_name: name.as_ptr(),
    };
    let (rc, h) = new(SMALL_ROOM, "", Some(&bytes), Some(o));
    assert_eq!(rc, RDW_OK, "{}", last());
    let (resets, frames) = drive(h, 30.0);
    assert!(resets > 0);
    let text = log(h, true);
    assert!(text.contains("rl:"), "the log names the model");
    assert!(text.contains("seed = 7"), "the seed is the scenario's");
    assert_eq!(replays(&text), frames.len());
    rdw_session_free(h);
    let joint = std::fs::read(root().join("models/rl-joint.onnx")).unwrap();
    let (rc, h) = new(SMALL_ROOM, "", Some(&joint), None);
    assert_eq!(rc, RDW_OK, "{}", last());
    drive(h, 5.0);
    rdw_session_free(h);
}

#[test]
fn a_panic_is_a_code_and_a_panicked_session_refuses_calls() {
    let rc = guard(|| panic!("on purpose"));
    assert_eq!(rc, RDW_ERR_PANIC);
    assert!(last().contains("on purpose"), "{}", last());
    let (_, h) = new("", "heuristic", None, None);
    let s = lookup(h).unwrap();
    // Poison the session's lock as a panic inside a call would.
    let _ = std::thread::spawn(move || {
        let _g = s.lock().unwrap();
        panic!("inside a call");
    })
    .join();
    assert_eq!(update(h, 0.0, 0.0, 0.0, 0.0).0, RDW_ERR_PANIC);
    assert!(last().contains("free it"), "{}", last());
    assert_eq!(rdw_session_free(h), RDW_OK);
}

#[test]
fn a_virtual_layout_in_the_room_file_is_walked_and_replays() {
    let room = format!("virtual = \"furnished\"\n{SMALL_ROOM}");
    let (rc, h) = new(&room, "arc", None, None);
    assert_eq!(rc, RDW_OK, "{}", last());
    let (_, frames) = drive(h, 20.0);
    let text = log(h, true);
    assert!(
        text.contains("furnished"),
        "the log's scenario keeps the layout"
    );
    assert_eq!(replays(&text), frames.len());
    assert_eq!(rdw_session_free(h), RDW_OK);
}
