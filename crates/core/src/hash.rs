//! FNV-1a 64 (Fowler, Noll, Vo), the one hash of the project: trajectory fingerprints (the
//! determinism report, the Python environment's check) and the suite's per-statistic seeds.
//! A word is hashed as its four little-endian bytes, so bytes and words mix into one state.

/// FNV-1a 64's offset basis.
pub const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a 64's prime.
pub const PRIME: u64 = 0x0100_0000_01b3;

/// An FNV-1a 64 state: feed it bytes, words or f32 bits, read it with `finish` or `hex`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(OFFSET)
    }
}

impl Fnv {
    /// A state starting from `basis` instead of the offset basis (the suite mixes its seed
    /// in as `OFFSET ^ seed`).
    pub const fn with_basis(basis: u64) -> Fnv {
        Fnv(basis)
    }

    /// Hashes `b`, byte by byte.
    pub fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 = (self.0 ^ x as u64).wrapping_mul(PRIME);
        }
    }

    /// Hashes a 32-bit word as its little-endian bytes.
    pub fn word(&mut self, w: u32) {
        self.bytes(&w.to_le_bytes());
    }

    /// Hashes an f32 by its bits (one word).
    pub fn f32(&mut self, x: f32) {
        self.word(x.to_bits());
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }

    /// The hash so far as 16 lower-case hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// FNV-1a 64 of `b`.
pub fn fnv1a(b: &[u8]) -> u64 {
    let mut h = Fnv::default();
    h.bytes(b);
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_test_vectors() {
        // The reference vectors of the FNV specification (draft-eastlake-fnv).
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn a_word_is_its_little_endian_bytes() {
        let (mut a, mut b) = (Fnv::default(), Fnv::default());
        a.word(0x6261_6f66); // "foab" little-endian
        b.bytes(b"foab");
        assert_eq!(a, b);
        let mut c = Fnv::default();
        c.f32(1.5);
        let mut d = Fnv::default();
        d.bytes(&1.5f32.to_le_bytes());
        assert_eq!(c.hex(), d.hex());
        assert_eq!(c.hex().len(), 16);
    }
}
