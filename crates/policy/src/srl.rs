//! Strauss et al.'s trained steering policies, run unchanged through tract: R. R. Strauss,
//! R. Ramanujan, A. Becker, T. C. Peck, "A Steering Algorithm for Redirected Walking Using
//! Reinforcement Learning", IEEE TVCG 26(5), 2020 ("SRL"). The five nets (one per square
//! tracking space of 10, 20, 30, 40 and 50 m) are the ONNX files OpenRDW ships
//! (yaoling1997/OpenRDW, `OpenRDW/Assets/OpenRDW/Resources/SRLNet_*.onnx`, Apache-2.0), kept with the project
//! in `models/srl/` and built into the binary.
//!
//! What the net reads and gives, and how its action becomes gains, follows OpenRDW's
//! `Scripts/Redirection/Redirectors/DeepLearning_Redirector.cs` (`AddState`,
//! `InjectRedirection`) and its `GlobalConfiguration.cs` (the gain ranges):
//!
//! - state: (x, y, heading) of the user in the tracked space, x and y mapped from the tracked
//!   space's bounding box to [0, 1], heading (signed angle from +x) from [-180, 180] degrees to
//!   [0, 1]; the input is the last 10 states, oldest first, [1, 30].
//! - a new state, and one forward pass, every 20 frames at 60 frames per second (every 1/3 s
//!   of redirection time); the action is held in between (OpenRDW: `waitTime = 20`,
//!   `(cnt - 1) % waitTime == 0`, `targetFPS = 60`). At the start and after every reset the
//!   history is refilled with 10 copies of the current state (`ifJustEndReset`).
//! - output `24`, the action mean in [-1, 1]: (translation, rotation, curvature), each mapped
//!   linearly to OpenRDW's ranges (`MIN_TRANS_GAIN` -0.14 .. `MAX_TRANS_GAIN` 0.26,
//!   `MIN_ROT_GAIN` -0.2 .. `MAX_ROT_GAIN` 0.49, curvature +-1 / `CURVATURE_RADIUS` 7.5 per m).
//!
//! Coordinates. Unity is left-handed, y up; OpenRDW flattens a position or direction to the
//! pair (x, z) (`Utilities.FlattenedPos2D`/`FlattenedDir2D`) and takes the heading as
//! `Vector2.SignedAngle(Vector2.right, (x, z))`, which is atan2(z, x): counter-clockwise
//! positive in the (x, z) plane. Our plane is (x, z) with headings atan2(z, x) too, so
//! positions and headings map as they are (our x = Unity x, our z = Unity z = the net's "y").
//! Seen from above with +x right and +z up, Unity's positive rotation about +y (forward +z
//! toward right +x) is clockwise, and so decreases atan2(z, x): Unity's "clockwise" is our
//! "clockwise" (decreasing heading). OpenRDW's `InjectCurvature(g_c * d * Rad2Deg)` rotates the
//! user's whole rig (tracked space and head) clockwise about the head by g_c * d; the simulated
//! walker then turns back counter-clockwise to face its virtual waypoint, so the physical
//! heading in the tracked space *increases* by g_c * d. Our positive `g_C` decreases the
//! physical heading, hence `g_C = -g_c`.
//!
//! Translation: OpenRDW adds `g_t * deltaPos` to the virtual motion, so `g_T = 1 + g_t`
//! (0.86 .. 1.26, exactly our clamp). Rotation: it adds `g_r * deltaDir` of virtual turn to
//! every head turn, so `g_R = 1 + g_r` (0.8 .. 1.49; the step clamps it to 0.67 .. 1.24).

use crate::Error;
use rdw_core::{Context, Gains, Info, Redirector, Registry, Space, Vec2};
use std::collections::VecDeque;
use std::sync::{Arc, OnceLock};
use tract_onnx::prelude::*;

/// The square sizes (m) the nets were trained for, in file order.
pub const SIZES: [u32; 5] = [10, 20, 30, 40, 50];

/// The five nets as shipped (`models/srl/SRLNet_N.onnx`, copied unchanged from OpenRDW),
/// compiled in natively. In wasm32 the page hands them over with [`set_net`] after its first
/// frame instead (0.8 MB that the first paint does not need).
#[cfg(not(target_arch = "wasm32"))]
const BYTES: [&[u8]; 5] = [
    include_bytes!("../../../models/srl/SRLNet_10.onnx"),
    include_bytes!("../../../models/srl/SRLNet_20.onnx"),
    include_bytes!("../../../models/srl/SRLNet_30.onnx"),
    include_bytes!("../../../models/srl/SRLNet_40.onnx"),
    include_bytes!("../../../models/srl/SRLNet_50.onnx"),
];

/// States in the input (DeepLearning_Redirector.cs: the last 10 of `states`).
pub const STATES: usize = 10;
/// The input width: 10 states of (x, y, heading).
pub const INPUT_SIZE: usize = 3 * STATES;
/// Seconds between states and forward passes: 20 frames at 60 frames per second
/// (DeepLearning_Redirector.cs `waitTime = 20`; GlobalConfiguration.cs `targetFPS = 60`).
pub const STATE_PERIOD_S: f64 = 20.0 / 60.0;
/// The input's name in the files.
pub const INPUT: &str = "input";
/// The output holding the action mean (DeepLearning_Redirector.cs `PeekOutput("24")`).
pub const ACTION_MEAN: &str = "24";

/// OpenRDW's translation offset range (GlobalConfiguration.cs `MIN_TRANS_GAIN`,
/// `MAX_TRANS_GAIN`): virtual motion is `(1 + g_t)` times physical.
pub const TRANS_OFFSET: (f32, f32) = (-0.14, 0.26);
/// OpenRDW's rotation offset range (GlobalConfiguration.cs `MIN_ROT_GAIN`, `MAX_ROT_GAIN`):
/// a virtual turn is `(1 + g_r)` times the physical one.
pub const ROT_OFFSET: (f32, f32) = (-0.2, 0.49);
/// OpenRDW's curvature radius (GlobalConfiguration.cs `CURVATURE_RADIUS = 7.5`): the action
/// maps to +-1/7.5 per metre.
pub const CURVATURE_RADIUS: f32 = 7.5;

/// OpenRDW's `Convert(l1, r1, l2, r2, v)`: `v` mapped linearly from [l1, r1] to [l2, r2].
fn convert(l1: f32, r1: f32, l2: f32, r2: f32, v: f32) -> f32 {
    (v - l1) / (r1 - l1) * (r2 - l2) + l2
}

/// One SRL state of a pose in `space`: x and z mapped from the bounding box to [0, 1] and
/// the heading (radians CCW from +x, any value) from [-180, 180] degrees to [0, 1]
/// (DeepLearning_Redirector.cs `AddState`; see the module comment for the frames). A box side
/// of zero length gives 0.5 on that axis.
pub fn state(space: &Space, pos: Vec2, heading: f32) -> [f32; 3] {
    let (lo, hi) = space.bounds();
    let axis = |v: f32, l: f32, h: f32| {
        if h - l > 0.0 && (h - l).is_finite() {
            convert(l, h, 0.0, 1.0, v)
        } else {
            0.5
        }
    };
    let deg = rdw_core::geom::math::wrap_angle(heading).to_degrees();
    [
        axis(pos.x, lo.x, hi.x),
        axis(pos.y, lo.y, hi.y),
        convert(-180.0, 180.0, 0.0, 1.0, deg),
    ]
}

/// The gains of one SRL action (translation, rotation, curvature in [-1, 1], not clipped:
/// OpenRDW does not clip, the step clamps the gains).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SrlGains {
    /// `g_T = 1 + g_t`, `g_t` mapped from [-1, 1] to [-0.14, 0.26].
    pub translation: f32,
    /// `g_R = 1 + g_r`, `g_r` mapped from [-1, 1] to [-0.2, 0.49] (virtual over physical turn).
    pub rotation: f32,
    /// `g_C = -g_c`, `g_c` mapped from [-1, 1] to [-1/7.5, 1/7.5] per metre (OpenRDW's
    /// positive curvature turns the physical path counter-clockwise, ours clockwise).
    pub curvature: f32,
}

/// The gains of an action mean `a` (DeepLearning_Redirector.cs `InjectRedirection`).
pub fn gains_from_action(a: [f32; 3]) -> SrlGains {
    SrlGains {
        translation: 1.0 + convert(-1.0, 1.0, TRANS_OFFSET.0, TRANS_OFFSET.1, a[0]),
        rotation: 1.0 + convert(-1.0, 1.0, ROT_OFFSET.0, ROT_OFFSET.1, a[1]),
        curvature: -convert(
            -1.0,
            1.0,
            -1.0 / CURVATURE_RADIUS,
            1.0 / CURVATURE_RADIUS,
            a[2],
        ),
    }
}

/// Which net suits `space`: OpenRDW takes the square's side, or for any other shape the mean
/// of the bounding box's two sides, and the size in 10, 20, .. 50 nearest to it, the smaller on
/// a tie (DeepLearning_Redirector.cs `InjectRedirection`, `targetW`). Index into `SIZES`.
pub fn pick(space: &Space) -> usize {
    let e = space.extent();
    let width = (e.x + e.y) / 2.0;
    let mut best = 0;
    for (i, &w) in SIZES.iter().enumerate().skip(1) {
        if (SIZES[best] as f32 - width).abs() > (w as f32 - width).abs() {
            best = i;
        }
    }
    best
}

type Plan = Arc<TypedRunnableModel>;

/// The optimised plans, built once per process from the shipped bytes.
static PLANS: [OnceLock<Result<Plan, Error>>; 5] = [const { OnceLock::new() }; 5];

fn build(bytes: &[u8]) -> Result<Plan, Error> {
    let tract = |e: TractError| Error::Corrupt(format!("{e:#}").replace('\n', " "));
    let mut model = tract_onnx::onnx()
        .model_for_read(&mut &bytes[..])
        .map_err(tract)?;
    model.select_outputs_by_name([ACTION_MEAN]).map_err(tract)?;
    let model = model
        .with_input_fact(0, f32::fact([1, INPUT_SIZE]).into())
        .map_err(tract)?;
    let typed = model.into_optimized().map_err(tract)?;
    let fact = typed.output_fact(0).map_err(tract)?;
    if fact.datum_type != f32::datum_type() || fact.shape.as_concrete() != Some(&[1, 3]) {
        return Err(Error::Shape(format!(
            "SRL output {ACTION_MEAN} is {:?} {:?}, float32 [1, 3] expected",
            fact.datum_type, fact.shape
        )));
    }
    typed.into_runnable().map_err(tract)
}

#[cfg(not(target_arch = "wasm32"))]
fn net_bytes(i: usize) -> Result<&'static [u8], Error> {
    BYTES
        .get(i)
        .copied()
        .ok_or_else(|| Error::Shape(format!("no SRL net number {i}")))
}

#[cfg(target_arch = "wasm32")]
static GIVEN: [OnceLock<Vec<u8>>; 5] = [const { OnceLock::new() }; 5];

/// Natively the nets are compiled in: the bytes are not needed (only the index is checked).
#[cfg(not(target_arch = "wasm32"))]
pub fn set_net(i: usize, _bytes: Vec<u8>) -> Result<(), Error> {
    net_bytes(i).map(|_| ())
}

/// Gives net `i` of `SIZES` its bytes (wasm32: the page fetches `models/srl/`); the first
/// bytes given stay.
#[cfg(target_arch = "wasm32")]
pub fn set_net(i: usize, bytes: Vec<u8>) -> Result<(), Error> {
    let cell = GIVEN
        .get(i)
        .ok_or_else(|| Error::Shape(format!("no SRL net number {i} (0 to 4)")))?;
    let _ = cell.set(bytes);
    Ok(())
}

#[cfg(target_arch = "wasm32")]
fn net_bytes(i: usize) -> Result<&'static [u8], Error> {
    GIVEN
        .get(i)
        .ok_or_else(|| Error::Shape(format!("no SRL net number {i}")))?
        .get()
        .map(|v| v.as_slice())
        .ok_or_else(|| Error::Io {
            path: format!("models/srl/SRLNet_{}.onnx", SIZES[i]),
            message: "not loaded yet (the page fetches the SRL nets after its first frame)".into(),
        })
}

/// The plan of net `i` (an index into `SIZES`).
fn plan(i: usize) -> Result<Plan, Error> {
    let bytes = net_bytes(i)?;
    PLANS[i]
        .get_or_init(|| {
            #[cfg(not(target_arch = "wasm32"))]
            let r = std::panic::catch_unwind(|| build(bytes)).unwrap_or_else(|_| {
                Err(Error::Corrupt("tract could not translate the graph".into()))
            });
            #[cfg(target_arch = "wasm32")]
            let r = build(bytes);
            r
        })
        .clone()
}

/// One loaded SRL net with its own run state.
pub struct SrlNet {
    size: u32,
    state: TypedSimpleState,
}

impl SrlNet {
    /// Net `i` of `SIZES` (0 = 10 m, .., 4 = 50 m).
    pub fn load(i: usize) -> Result<SrlNet, Error> {
        let p = plan(i)?;
        let state = p
            .spawn()
            .map_err(|e| Error::Corrupt(format!("{e:#}").replace('\n', " ")))?;
        Ok(SrlNet {
            size: SIZES[i],
            state,
        })
    }
    /// The square side (m) it was trained for.
    pub fn size(&self) -> u32 {
        self.size
    }
    /// The action mean for one input (10 states, oldest first); NaN or infinite is an error.
    pub fn act(&mut self, input: &[f32; INPUT_SIZE]) -> Result<[f32; 3], Error> {
        let t =
            Tensor::from_shape(&[1, INPUT_SIZE], input).map_err(|e| Error::Run(e.to_string()))?;
        let out = self
            .state
            .run(tvec![t.into()])
            .map_err(|e| Error::Run(format!("{e:#}").replace('\n', " ")))?;
        let v = out
            .first()
            .ok_or_else(|| Error::Run("no output".into()))?
            .to_plain_array_view::<f32>()
            .map_err(|e| Error::Run(e.to_string()))?
            .iter()
            .copied()
            .collect::<Vec<f32>>();
        let a: [f32; 3] = v
            .as_slice()
            .try_into()
            .map_err(|_| Error::Run(format!("{} action values, 3 expected", v.len())))?;
        if let Some((index, &value)) = a.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFinite { index, value });
        }
        Ok(a)
    }
}

/// Strauss et al. 2020's SRL steering (translation, rotation and curvature gains from the
/// last 10 states, every 1/3 s), with the paper framework's T2F reset: OpenRDW pairs no
/// resetter with it (the resetter is chosen on its own; OpenRDW's usual one is the 2:1 turn,
/// `TwoOneTurnResetter.cs`, a physical 180-degree turn).
///
/// Timing: OpenRDW counts redirection frames and at every 20th (1/3 s) pushes the current
/// state and runs the net once; the action is held until the next. We do the same on
/// `ctx.time_s()`: a state and a forward pass at the first decision at or after each multiple
/// of 1/3 s (with 0.1 s steps: at steps 0, 4, 7, 10, 14, ..). The refill after a reset happens
/// at the first decision after it, with the new heading, as OpenRDW's `ifJustEndReset`.
pub struct Srl {
    /// `Some(i)`: always net `i`; `None`: the net is picked from the room at first use.
    fixed: Option<usize>,
    net: Option<SrlNet>,
    states: VecDeque<[f32; 3]>,
    refill: bool,
    /// Index k of the next state: due at `k / 3` s.
    next: u64,
    action: [f32; 3],
    /// -1 as derived (see the module comment); +1 flips it (tests of the sign only).
    curvature_sign: f32,
}

impl Srl {
    /// The net nearest the room's size, picked at the first decision (`pick`).
    pub fn auto() -> Self {
        Srl {
            fixed: None,
            net: None,
            states: VecDeque::with_capacity(STATES + 1),
            refill: true,
            next: 0,
            action: [0.0; 3],
            curvature_sign: -1.0,
        }
    }
    /// Always net `i` of `SIZES`.
    pub fn with_net(i: usize) -> Self {
        Srl {
            fixed: Some(i.min(SIZES.len() - 1)),
            ..Srl::auto()
        }
    }
    /// The square side (m) of the net in use (`None` before the first decision of `auto`).
    pub fn size(&self) -> Option<u32> {
        self.net
            .as_ref()
            .map(|n| n.size())
            .or(self.fixed.map(|i| SIZES[i]))
    }
    /// The current input: the last 10 states, oldest first.
    pub fn input(&self) -> [f32; INPUT_SIZE] {
        let mut x = [0.0; INPUT_SIZE];
        for (j, s) in self.states.iter().rev().take(STATES).rev().enumerate() {
            x[3 * j..3 * j + 3].copy_from_slice(s);
        }
        x
    }
    /// The action held now (the last forward pass; zeros before the first).
    pub fn action(&self) -> [f32; 3] {
        self.action
    }
    /// Flips the curvature sign (for the test that the derived sign is the better one).
    #[doc(hidden)]
    pub fn flipped_curvature(mut self) -> Self {
        self.curvature_sign = -self.curvature_sign;
        self
    }

    fn err(ctx: &Context, e: Error) -> rdw_core::Error {
        rdw_core::Error::Part {
            part: "controller".into(),
            step: ctx.step(),
            message: format!("SRL: {e}"),
        }
    }

    fn push(&mut self, s: [f32; 3]) {
        if self.states.len() == STATES {
            self.states.pop_front();
        }
        self.states.push_back(s);
    }

    /// Loads the net if needed, refills after a start or reset, and pushes a state and runs
    /// the net when one is due. Returns the gains of the action held.
    fn update(&mut self, ctx: &Context) -> Result<SrlGains, rdw_core::Error> {
        if self.net.is_none() {
            let i = self.fixed.unwrap_or_else(|| pick(ctx.space()));
            self.net = Some(SrlNet::load(i).map_err(|e| Self::err(ctx, e))?);
        }
        let u = ctx.user();
        let s = state(ctx.space(), u.phys_pos, u.phys_heading);
        if self.refill {
            self.states.clear();
            (0..STATES).for_each(|_| self.push(s));
            self.refill = false;
        }
        let t = ctx.time_s();
        // State k is due at k/3 s; 1e-9 s absorbs the rounding of step x 0.1.
        if t.is_finite() && t * 3.0 + 1e-9 >= self.next as f64 {
            self.push(s);
            let input = self.input();
            let net = self.net.as_mut().expect("loaded above");
            self.action = net.act(&input).map_err(|e| Self::err(ctx, e))?;
            // The next multiple of 1/3 s after now (a long turn or reset skips, not bursts).
            self.next = (t * 3.0 + 1e-9).floor() as u64 + 1;
        }
        let mut g = gains_from_action(self.action);
        g.curvature *= -self.curvature_sign;
        Ok(g)
    }
}

impl Redirector for Srl {
    fn gains(&mut self, ctx: &Context) -> Result<Gains, rdw_core::Error> {
        let g = self.update(ctx)?;
        Ok(Gains {
            translation: g.translation,
            curvature: g.curvature,
        })
    }
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        self.update(ctx).map(|g| g.translation)
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        self.update(ctx).map(|g| g.curvature)
    }
    /// `1 + g_r` of the action held (OpenRDW applies it to every head turn).
    fn rotation_gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        self.update(ctx).map(|g| g.rotation)
    }
    /// T2F (the trait's default), and the history is refilled at the next decision.
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        self.refill = true;
        Ok(ctx
            .space()
            .furthest_free(ctx.user().phys_pos, ctx.reset_buffer())
            .0)
    }
    fn restart(&mut self) {
        let keep = self.fixed.and(self.net.take());
        *self = Srl {
            fixed: self.fixed,
            net: keep,
            curvature_sign: self.curvature_sign,
            ..Srl::auto()
        };
    }
}

const CITATION: &str = "Strauss et al. 2020 (IEEE TVCG 26(5)); nets from OpenRDW (Li et al. 2021)";

/// Registers `srl` (the net nearest the room's size) and `srl-10` .. `srl-50`.
pub(crate) fn register(r: &mut Registry) {
    r.register_redirector(
        Info::new(
            "srl",
            "Strauss et al.'s trained SRL steering (translation, rotation, curvature from the last 10 poses every 1/3 s), the net trained for the square nearest the room's size, T2F resets",
            CITATION,
        ),
        || Box::new(Srl::auto()),
    );
    for (i, w) in SIZES.iter().enumerate() {
        r.register_redirector(
            Info::new(
                &format!("srl-{w}"),
                &format!(
                    "Strauss et al.'s trained SRL steering, the net trained in a {w} x {w} m square, T2F resets"
                ),
                CITATION,
            ),
            move || Box::new(Srl::with_net(i)),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rdw_core::scenario::{ObstacleSpec, RoomSpec};
    use rdw_core::{ControllerSpec, Pose, RoomShape, Scenario, User};
    use std::f32::consts::PI;

    fn room(w: f32, d: f32) -> Space {
        Space::new(&RoomShape::Rect { width: w, depth: d }).unwrap()
    }

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-5
    }

    #[test]
    fn state_of_a_pose_by_hand() {
        // 10 x 10 room centred on the origin: the box is [-5, 5] on both axes.
        let s = room(10.0, 10.0);
        // (2, -3) facing +z (90 deg): x = (2 + 5) / 10 = 0.7, y = (-3 + 5) / 10 = 0.2,
        // heading (90 + 180) / 360 = 0.75.
        let v = state(&s, Vec2::new(2.0, -3.0), PI / 2.0);
        assert!(
            close(v[0], 0.7) && close(v[1], 0.2) && close(v[2], 0.75),
            "{v:?}"
        );
        // Heading -135 deg: (-135 + 180) / 360 = 0.125; 270 deg wraps to -90: 90 / 360 = 0.25;
        // 0 deg (+x): 0.5.
        assert!(close(state(&s, Vec2::ZERO, -0.75 * PI)[2], 0.125));
        assert!(close(state(&s, Vec2::ZERO, 1.5 * PI)[2], 0.25));
        assert_eq!(state(&s, Vec2::ZERO, 0.0), [0.5, 0.5, 0.5]);
        // A corner (-5, 5): 0 and 1. A 20 x 10 room: x = (2 + 10) / 20 = 0.6.
        let c = state(&s, Vec2::new(-5.0, 5.0), 0.0);
        assert_eq!((c[0], c[1]), (0.0, 1.0));
        assert!(close(
            state(&room(20.0, 10.0), Vec2::new(2.0, 0.0), 0.0)[0],
            0.6
        ));
    }

    #[test]
    fn action_to_gains_by_hand() {
        // a = 0: g_t = -0.14 + 0.5 * 0.40 = 0.06, g_r = -0.2 + 0.5 * 0.69 = 0.145, g_c = 0.
        let g = gains_from_action([0.0, 0.0, 0.0]);
        assert!(close(g.translation, 1.06) && close(g.rotation, 1.145) && g.curvature == 0.0);
        // Ends: 1 + 0.26, 1 - 0.2, and OpenRDW's +1/7.5 is our -1/7.5 (the sign flip).
        let g = gains_from_action([1.0, -1.0, 1.0]);
        assert!(
            close(g.translation, 1.26) && close(g.rotation, 0.8),
            "{g:?}"
        );
        assert!(close(g.curvature, -1.0 / 7.5), "{g:?}");
        let g = gains_from_action([-1.0, 1.0, -0.5]);
        assert!(
            close(g.translation, 0.86) && close(g.rotation, 1.49),
            "{g:?}"
        );
        // -(-0.5 / 7.5) = 0.0666..
        assert!(close(g.curvature, 0.5 / 7.5), "{g:?}");
    }

    #[test]
    fn the_net_nearest_the_room() {
        let size = |w, d| SIZES[pick(&room(w, d))];
        assert_eq!(size(10.0, 10.0), 10);
        // 15 is 5 from both 10 and 20: OpenRDW keeps the smaller.
        assert_eq!(size(15.0, 15.0), 10);
        assert_eq!(size(16.0, 16.0), 20);
        // A rectangle: the mean of its sides, (8 + 32) / 2 = 20.
        assert_eq!(size(8.0, 32.0), 20);
        assert_eq!(size(44.0, 44.0), 40);
        assert_eq!(size(100.0, 100.0), 50);
        assert_eq!(size(3.0, 3.0), 10);
    }

    #[test]
    fn every_net_loads_and_acts() {
        for (i, &w) in SIZES.iter().enumerate() {
            let mut n = SrlNet::load(i).unwrap();
            assert_eq!(n.size(), w);
            let a = n.act(&[0.5; INPUT_SIZE]).unwrap();
            assert!(a.iter().all(|v| v.is_finite()), "{a:?}");
            // The same input twice: the same action (no state kept between runs).
            assert_eq!(a, n.act(&[0.5; INPUT_SIZE]).unwrap());
        }
    }

    /// A decision of `srl` at `step` (time step x 0.1 s) with the user at `pos`, `heading`.
    fn decide(srl: &mut Srl, s: &Space, step: u64, pos: Vec2, heading: f32) -> Gains {
        let user = User::at(pos, heading);
        let history = std::collections::VecDeque::<Pose>::new();
        let ctx = Context::new(&user, s, 0.2, step, (1.0, 0.0), &history);
        srl.gains(&ctx).unwrap()
    }

    #[test]
    fn history_every_third_of_a_second_and_refilled_after_a_reset() {
        let s = room(10.0, 10.0);
        let mut srl = Srl::with_net(0);
        // The user walks along +x from the centre, 0.1 m a step, facing +x.
        let at = |k: u64| Vec2::new(0.1 * k as f32, 0.0);
        let g0 = decide(&mut srl, &s, 0, at(0), 0.0);
        // Step 0: 10 copies of (0.5, 0.5, 0.5), then the state of t = 0 pushed (one more copy).
        assert_eq!(srl.input(), [0.5; INPUT_SIZE]);
        let a0 = srl.action();
        // Steps 1-3 (t = 0.1 .. 0.3 < 1/3): no new state, the action held.
        for k in 1..4 {
            assert_eq!(decide(&mut srl, &s, k, at(k), 0.0), g0);
            assert_eq!(srl.input(), [0.5; INPUT_SIZE]);
        }
        // Step 4 (t = 0.4 >= 1/3): the state at x = 0.4: (0.4 + 5) / 10 = 0.54 comes last.
        decide(&mut srl, &s, 4, at(4), 0.0);
        let x = srl.input();
        assert!(x[..27].iter().all(|&v| v == 0.5));
        assert!(
            close(x[27], 0.54) && x[28] == 0.5 && x[29] == 0.5,
            "{:?}",
            &x[27..]
        );
        // Steps 5, 6 (t < 2/3) add nothing; step 7 (t = 0.7) adds x = 0.57; step 10 (t = 1.0,
        // exactly 3/3) adds x = 0.6.
        for k in 5..11 {
            decide(&mut srl, &s, k, at(k), 0.0);
        }
        let x = srl.input();
        assert!(x[..21].iter().all(|&v| v == 0.5));
        assert!(close(x[24], 0.57) && close(x[27], 0.6), "{:?}", &x[21..]);
        // A reset at step 11, then the next decision at (1, 1) facing +z refills all ten with
        // (0.6, 0.6, 0.75); t = 1.1 is before 4/3, so no forward pass: the action is held.
        let a10 = srl.action();
        let user = User::at(Vec2::new(1.0, 1.0), 0.0);
        let history = std::collections::VecDeque::<Pose>::new();
        let ctx = Context::new(&user, &s, 0.2, 11, (1.0, 0.0), &history);
        srl.reset_heading(&ctx).unwrap();
        decide(&mut srl, &s, 11, Vec2::new(1.0, 1.0), PI / 2.0);
        let x = srl.input();
        for j in 0..STATES {
            assert!(close(x[3 * j], 0.6) && close(x[3 * j + 1], 0.6) && close(x[3 * j + 2], 0.75));
        }
        assert_eq!(srl.action(), a10);
        // A restart forgets it all: step 0 again gives the first action again.
        srl.restart();
        decide(&mut srl, &s, 0, at(0), 0.0);
        assert_eq!(srl.action(), a0);
    }

    #[test]
    fn rotation_gain_is_one_plus_the_rotation_offset() {
        let s = room(10.0, 10.0);
        let mut srl = Srl::with_net(0);
        let user = User::at(Vec2::ZERO, 0.0);
        let history = std::collections::VecDeque::<Pose>::new();
        let ctx = Context::new(&user, &s, 0.2, 0, (1.0, 0.0), &history);
        let g = srl.rotation_gain(&ctx).unwrap();
        let a = srl.action();
        // g_R = 1 + (-0.2 + (a1 + 1) / 2 * 0.69).
        assert!(
            close(g, 1.0 + (-0.2 + (a[1] + 1.0) / 2.0 * 0.69)),
            "{g} {a:?}"
        );
        assert!(g.is_finite());
    }

    fn scenario(size: f32, obstacles: usize, name: &str, seed: u64) -> Scenario {
        Scenario {
            room: RoomSpec {
                width: size,
                depth: size,
                ..RoomSpec::default()
            },
            obstacles: ObstacleSpec {
                random: obstacles,
                ..ObstacleSpec::default()
            },
            steps: 20_000,
            seed,
            controller: ControllerSpec::whole(name),
            ..Scenario::default()
        }
    }

    fn registry() -> Registry {
        let mut reg = Registry::builtin();
        crate::register(&mut reg, |f| {
            Err(Error::Io {
                path: f.into(),
                message: "no files here".into(),
            })
        });
        reg
    }

    /// Walks `steps` steps; checks the user never stands inside an obstacle or outside.
    fn walk(reg: &Registry, s: &Scenario, steps: u64) -> rdw_core::Summary {
        let mut j = reg.journey(s).unwrap();
        for _ in 0..steps {
            j.step(&mut ()).unwrap();
            let p = j.sim.user().phys_pos;
            assert!(
                j.sim.space().is_free(p),
                "inside at {p} (step {})",
                j.sim.steps()
            );
        }
        j.summary()
    }

    #[test]
    fn registered_and_walks_20000_steps() {
        let reg = registry();
        let names: Vec<&str> = reg.redirectors().map(|i| i.name.as_str()).collect();
        for n in ["srl", "srl-10", "srl-20", "srl-30", "srl-40", "srl-50"] {
            assert!(names.contains(&n), "{n} not in {names:?}");
        }
        let a = walk(&reg, &scenario(10.0, 0, "srl", 3), 20_000);
        assert_eq!(a.steps, 20_000);
        assert!(a.resets > 0 && a.physical_m > 1500.0, "{a:?}");
        let b = walk(&reg, &scenario(15.0, 3, "srl", 3), 20_000);
        assert_eq!(b.steps, 20_000);
        // Same seed twice: the same summary.
        assert_eq!(b, walk(&reg, &scenario(15.0, 3, "srl", 3), 20_000));
        let c = walk(&reg, &scenario(15.0, 3, "srl-20", 3), 20_000);
        assert_ne!(
            b, c,
            "srl in 15 x 15 m should pick the 10 m net, not the 20 m one"
        );
    }

    /// The curvature sign derived in the module comment steers better than its opposite:
    /// with the opposite sign the net's curvature works against its own plan.
    #[test]
    fn derived_curvature_sign_beats_the_flipped_one() {
        let mut reg = registry();
        reg.register_redirector(Info::new("srl-flipped", "-", "-"), || {
            Box::new(Srl::with_net(0).flipped_curvature())
        });
        let s = |n| scenario(10.0, 0, n, 5);
        let right = walk(&reg, &s("srl-10"), 20_000);
        let flipped = walk(&reg, &s("srl-flipped"), 20_000);
        eprintln!(
            "10 x 10 m, 20000 steps: derived sign {} resets, flipped {} resets",
            right.resets, flipped.resets
        );
        assert!(right.resets < flipped.resets, "{right:?} {flipped:?}");
    }

    /// Strauss et al.'s claim (SRL beats S2C on simulated paths in the squares it was trained
    /// for), here with T2F resets for both and our random path: resets per 100 m.
    /// `cargo test -p rdw-policy --release --lib srl::tests::against_s2c -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn against_s2c() {
        let reg = registry();
        for w in SIZES {
            let mut line = format!("{w} x {w} m:");
            for (label, spec) in [
                ("srl", ControllerSpec::whole("srl")),
                ("s2c", ControllerSpec::parts("none", "t2f", "s2c")),
                ("heuristic", ControllerSpec::parts("actg", "t2f", "s2c")),
            ] {
                let mut total = 0.0;
                for seed in 1..=3 {
                    let mut s = scenario(w as f32, 0, "srl", seed);
                    s.steps = 100_000;
                    s.controller = spec.clone();
                    let mut j = reg.journey(&s).unwrap();
                    j.run(100_000, &mut ()).unwrap();
                    total += j.summary().resets_per_100m;
                }
                line += &format!("  {label} {:.2}", total / 3.0);
            }
            eprintln!("{line} resets/100 m (mean of seeds 1-3, 100000 steps)");
        }
    }

    /// Speed: `cargo test -p rdw-policy --release --lib srl::tests::speed -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn speed() {
        let reg = registry();
        let mut s = scenario(15.0, 3, "srl", 1);
        s.steps = 100_000;
        let mut j = reg.journey(&s).unwrap();
        let t = std::time::Instant::now();
        j.run(100_000, &mut ()).unwrap();
        let dt = t.elapsed().as_secs_f64();
        let sum = j.summary();
        eprintln!(
            "srl, 15 x 15 m, 3 obstacles, 100000 steps: {:.3} s, {:.0} steps/s, {} resets",
            dt,
            100_000.0 / dt,
            sum.resets
        );
    }
}
