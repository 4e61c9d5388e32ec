//! The policies' own forward pass: a tanh MLP in plain f32 loops, the one definition the
//! trainer's rollouts and the deployed policy share, and the network it runs (`MlpPolicy`,
//! whose ONNX reading and writing live in `onnx`, which builds on this module).
//!
//! Why by hand rather than tract: for a 64-128-128-k network at batch 1, tract's per-node
//! overhead is most of its 7 µs natively and 23 µs in wasm32 (docs/RESULTS.md), where these
//! loops take a fraction of it; and tract's native and wasm32 kernels round differently, so a
//! seed gave different RL walks in the page and in `rdw eval`. Here every output is
//! `b_j + x_0 w_0j + x_1 w_1j + ...` summed in input order with no fused multiply-add, and the
//! inner loop runs over outputs (independent sums), so the compiler vectorises it (SSE2, wasm
//! simd128) without reordering a sum: the same bits on every target.

/// tanh as Eigen's `generic_fast_tanh_float`: a [13/6] rational fit on [-7.99, 7.99], within
/// 5e-7 (about 7 ulps) of tanh. Why not `f32::tanh`: the C library's tanhf (through expm1f)
/// was a third of the training time, one element at a time, and differs between platforms;
/// this is plain arithmetic, so it vectorises and gives the same bits everywhere. The trainer
/// (rollouts and its candle op) and the deployed policy use it, so they are one function.
#[inline(always)]
pub fn tanh(x: f32) -> f32 {
    const A: [f32; 7] = [
        4.893_524_6e-3,
        6.372_619_3e-4,
        1.485_722_4e-5,
        5.122_297e-8,
        -8.604_672e-11,
        2.000_188e-13,
        -2.760_768_5e-16,
    ];
    const B: [f32; 4] = [4.893_525e-3, 2.268_434_6e-3, 1.185_347_1e-4, 1.198_258_4e-6];
    let c = x.clamp(-7.998_812, 7.998_812);
    let x2 = c * c;
    let p = ((((((A[6] * x2 + A[5]) * x2 + A[4]) * x2 + A[3]) * x2 + A[2]) * x2 + A[1]) * x2
        + A[0])
        * c;
    let q = ((B[3] * x2 + B[2]) * x2 + B[1]) * x2 + B[0];
    let y = (p / q).clamp(-1.0, 1.0);
    if x.abs() < 4e-4 { x } else { y }
}

/// `y = b + x W` for `w` stored [inputs][outputs] (row i: input i's weight to each output),
/// each output summed from its bias in input order.
pub fn dense(w: &[f32], b: &[f32], x: &[f32]) -> Vec<f32> {
    let o = b.len();
    let mut y = vec![0.0; o];
    let mut j0 = 0;
    while j0 < o {
        let n = BLOCK.min(o - j0);
        let mut acc = [0.0f32; BLOCK];
        acc[..n].copy_from_slice(&b[j0..j0 + n]);
        if n == BLOCK {
            block(w, o, j0, x, &mut acc);
        } else {
            for (row, &xi) in w.chunks_exact(o).zip(x) {
                for (a, wj) in acc[..n].iter_mut().zip(&row[j0..j0 + n]) {
                    *a += xi * wj;
                }
            }
        }
        y[j0..j0 + n].copy_from_slice(&acc[..n]);
        j0 += n;
    }
    y
}

/// Outputs summed together by [`dense`]: their sums stay in registers across the inputs (8
/// SSE or simd128 registers) instead of a load and a store of y per input. The order of each
/// output's own sum is unchanged, so the bits are too.
const BLOCK: usize = 32;

/// `acc[k] += x_i w_i(j0 + k)` over the inputs in order, for one block of outputs. Natively
/// the compiler vectorises this loop.
#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
fn block(w: &[f32], o: usize, j0: usize, x: &[f32], acc: &mut [f32; BLOCK]) {
    for (row, &xi) in w.chunks_exact(o).zip(x) {
        let row: &[f32; BLOCK] = row[j0..j0 + BLOCK].try_into().expect("a block");
        for k in 0..BLOCK {
            acc[k] += xi * row[k];
        }
    }
}

/// [`block`] in simd128 by hand: the page's wasm is built for size (opt-level "s"), where the
/// compiler does not vectorise. A lane's multiply and add are the scalar ones (no fused
/// multiply-add in simd128), so the bits are those of the loop above.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
fn block(w: &[f32], o: usize, j0: usize, x: &[f32], acc: &mut [f32; BLOCK]) {
    use core::arch::wasm32::{f32x4_add, f32x4_mul, f32x4_splat, v128, v128_load, v128_store};
    // SAFETY: each array holds BLOCK values and q < BLOCK / 4, so the 16 bytes at value 4q are
    // inside it; v128_load and v128_store take unaligned addresses.
    let load = |r: &[f32; BLOCK], q: usize| unsafe { v128_load(r.as_ptr().add(4 * q).cast()) };
    let mut a: [v128; BLOCK / 4] = core::array::from_fn(|q| load(acc, q));
    for (row, &xi) in w.chunks_exact(o).zip(x) {
        let r: &[f32; BLOCK] = row[j0..j0 + BLOCK].try_into().expect("a block");
        let xv = f32x4_splat(xi);
        for (q, aq) in a.iter_mut().enumerate() {
            *aq = f32x4_add(*aq, f32x4_mul(xv, load(r, q)));
        }
    }
    for (q, aq) in a.iter().enumerate() {
        // SAFETY: as for `load`.
        unsafe { v128_store(acc.as_mut_ptr().add(4 * q).cast(), *aq) };
    }
}

/// A tanh MLP over `(w, b)` layers (w as in [`dense`]): tanh after every layer but the last.
pub fn forward<'a>(
    layers: impl ExactSizeIterator<Item = (&'a [f32], &'a [f32])>,
    x: &[f32],
) -> Vec<f32> {
    let n = layers.len();
    let mut x = x.to_vec();
    for (l, (w, b)) in layers.enumerate() {
        x = dense(w, b, &x);
        if l + 1 < n {
            x.iter_mut().for_each(|v| *v = tanh(*v));
        }
    }
    x
}

/// Normalises observations (one, or rows of `mean.len()` values one after another) as the
/// exported graph does: `clip((o - mean) * inv_std, +-clip)`.
pub fn normalise(obs: &[f32], mean: &[f32], inv_std: &[f32], clip: f32) -> Vec<f32> {
    obs.chunks(mean.len().max(1))
        .flat_map(|row| {
            row.iter()
                .zip(mean)
                .zip(inv_std)
                .map(|((o, m), s)| ((o - m) * s).clamp(-clip, clip))
        })
        .collect()
}

/// One dense layer: `y = x W^T + b`, `w` row-major `[outputs][inputs]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dense {
    /// Input length.
    pub inputs: usize,
    /// Output length.
    pub outputs: usize,
    /// Weights, `outputs` rows of `inputs` values.
    pub w: Vec<f32>,
    /// Biases, one per output.
    pub b: Vec<f32>,
}

/// The policy's mean network and its observation normalisation.
#[derive(Clone, Debug, PartialEq)]
pub struct MlpPolicy {
    /// Observation length n.
    pub obs_size: usize,
    /// Running mean of the observations (n values).
    pub obs_mean: Vec<f32>,
    /// 1 / sqrt(var + eps) of the observations (n values).
    pub obs_inv_std: Vec<f32>,
    /// Normalised observations are clipped to +-this (ML-Agents: 5).
    pub clip_obs: f32,
    /// Hidden layers, each followed by tanh.
    pub hidden: Vec<Dense>,
    /// The action-mean head (k outputs), followed by clip(-1, 1).
    pub head: Dense,
}

impl MlpPolicy {
    /// The number of actions k.
    pub fn actions(&self) -> usize {
        self.head.outputs
    }

    /// Checks that the sizes fit together.
    pub fn check(&self) -> Result<(), String> {
        let n = self.obs_size;
        if self.obs_mean.len() != n || self.obs_inv_std.len() != n {
            return Err(format!(
                "normalisation has {} / {} values, {n} expected",
                self.obs_mean.len(),
                self.obs_inv_std.len()
            ));
        }
        let mut prev = n;
        for (i, l) in self
            .hidden
            .iter()
            .chain(std::iter::once(&self.head))
            .enumerate()
        {
            if l.inputs != prev || l.w.len() != l.inputs * l.outputs || l.b.len() != l.outputs {
                return Err(format!(
                    "layer {i}: {} inputs ({} expected), {} weights, {} biases for {} outputs",
                    l.inputs,
                    prev,
                    l.w.len(),
                    l.b.len(),
                    l.outputs
                ));
            }
            prev = l.outputs;
        }
        Ok(())
    }

    /// The forward pass on one observation, as `Policy` runs our exports ([`Mlp`]).
    pub fn forward(&self, obs: &[f32]) -> Vec<f32> {
        Mlp::new(self).act(obs)
    }
}

/// An [`MlpPolicy`] ready to run: its layers' weights transposed to
/// [inputs][outputs] once, so a decision is normalise, [`forward`], clip to [-1, 1].
#[derive(Clone, Debug)]
pub struct Mlp {
    mean: Vec<f32>,
    inv_std: Vec<f32>,
    clip: f32,
    layers: Vec<(Vec<f32>, Vec<f32>)>,
}

impl Mlp {
    /// The runnable form of `p` (weights transposed).
    pub fn new(p: &MlpPolicy) -> Mlp {
        let t = |l: &Dense| {
            let mut w = vec![0.0; l.w.len()];
            for o in 0..l.outputs {
                for i in 0..l.inputs {
                    w[i * l.outputs + o] = l.w[o * l.inputs + i];
                }
            }
            (w, l.b.clone())
        };
        Mlp {
            mean: p.obs_mean.clone(),
            inv_std: p.obs_inv_std.clone(),
            clip: p.clip_obs,
            layers: p
                .hidden
                .iter()
                .chain(std::iter::once(&p.head))
                .map(t)
                .collect(),
        }
    }

    /// The deterministic action for one observation (the graph's
    /// `deterministic_continuous_actions`).
    pub fn act(&self, obs: &[f32]) -> Vec<f32> {
        let x = normalise(obs, &self.mean, &self.inv_std, self.clip);
        let layers = self
            .layers
            .iter()
            .map(|(w, b)| (w.as_slice(), b.as_slice()));
        let mut y = forward(layers, &x);
        y.iter_mut().for_each(|v| *v = v.clamp(-1.0, 1.0));
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tanh_is_within_5e_7_of_tanh() {
        let mut worst = 0.0f64;
        for i in -2_000_000..=2_000_000 {
            let x = i as f32 * 5e-6;
            worst = worst.max((tanh(x) as f64 - (x as f64).tanh()).abs());
        }
        for x in [-1e30f32, -20.0, -8.0, 8.0, 20.0, 1e30, 1e-39, -3e-4] {
            worst = worst.max((tanh(x) as f64 - (x as f64).tanh()).abs());
        }
        assert!(worst < 5e-7, "{worst}");
        assert!(tanh(f32::NAN).is_nan());
    }

    /// Blocks of outputs give each output the sum a plain loop over inputs gives, bit for bit
    /// (70 outputs: two full blocks and a part).
    #[test]
    fn blocked_dense_is_the_plain_sum() {
        let (i, o) = (37, 70);
        let mut s = 1u32;
        let mut r = || {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (s >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        let w: Vec<f32> = (0..i * o).map(|_| r()).collect();
        let b: Vec<f32> = (0..o).map(|_| r()).collect();
        let x: Vec<f32> = (0..i).map(|_| r() * 4.0).collect();
        let y = dense(&w, &b, &x);
        for j in 0..o {
            let mut want = b[j];
            for k in 0..i {
                want += x[k] * w[k * o + j];
            }
            assert_eq!(y[j].to_bits(), want.to_bits(), "output {j}");
        }
    }

    /// The sums run in input order from the bias: the same value as the written-out sum.
    #[test]
    fn dense_sums_in_input_order() {
        let w = [0.1f32, 0.2, 0.3, 0.4, 0.5, 0.6]; // 3 inputs x 2 outputs
        let b = [1.0f32, -1.0];
        let x = [3.0f32, -2.0, 0.7];
        let y = dense(&w, &b, &x);
        assert_eq!(y[0], ((1.0f32 + 3.0 * 0.1) + -2.0 * 0.3) + 0.7 * 0.5);
        assert_eq!(y[1], ((-1.0f32 + 3.0 * 0.2) + -2.0 * 0.4) + 0.7 * 0.6);
    }
}
