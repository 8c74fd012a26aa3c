//! Test support shared by every crate of the workspace (a dev-dependency only, never
//! in a product build): the deterministic random numbers of the property, fuzz-style
//! and numerical tests, one definition each instead of a copy per test file.
//!
//! Three generators, kept bit for bit as the tests had them so that every seeded case
//! stays the case it was: [`XorShift`] (Marsaglia's xorshift64, shifts 13/7/17),
//! [`SplitMix`] (splitmix64) and [`Lcg`] (Knuth's MMIX LCG). All give the same derived
//! draws through [`Random`].

/// Derived draws from a stream of 64-bit words.
pub trait Random {
    fn next_u64(&mut self) -> u64;

    /// Uniform in [0, 1), from the top 53 bits.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-1, 1).
    fn uniform(&mut self) -> f64 {
        self.unit() * 2.0 - 1.0
    }

    /// Uniform in `0..n` (`0` for `n = 0`), by remainder.
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// Uniform integer in `lo..=hi`, by remainder.
    fn int(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as i64
    }

    /// True with probability `p`.
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// `1` or `-1`, from the lowest bit.
    fn sign(&mut self) -> f64 {
        if self.next_u64() & 1 == 0 { 1.0 } else { -1.0 }
    }
}

/// xorshift64 (13, 7, 17); the seed must not be 0.
#[derive(Clone, Debug)]
pub struct XorShift(pub u64);

impl Random for XorShift {
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// The 64-bit linear congruential generator of Knuth's MMIX (any seed); its word is
/// the new state.
#[derive(Clone, Debug)]
pub struct Lcg(pub u64);

impl Random for Lcg {
    fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0
    }
}

/// splitmix64 (any seed).
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl Random for SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values: xorshift64(13, 7, 17) from seed 1 gives 1082269761 as its
    /// first word (by hand: 1 ^ 1<<13 = 8193; 8193 ^ 8193>>7 = 8257; 8257 ^ 8257<<17 =
    /// 8257 + 1082261504 = 1082269761); splitmix64 from seed 0 gives 0xe220a8397b1dcdaf
    /// (the published first output of the reference implementation).
    #[test]
    fn first_words_match_the_references() {
        assert_eq!(XorShift(1).next_u64(), 1_082_269_761);
        assert_eq!(SplitMix(0).next_u64(), 0xe220_a839_7b1d_cdaf);
        // MMIX from 0: the increment itself.
        assert_eq!(Lcg(0).next_u64(), 1_442_695_040_888_963_407);
        let mut r = SplitMix(7);
        for _ in 0..1000 {
            let u = r.uniform();
            assert!((-1.0..1.0).contains(&u));
            assert!(r.below(3) < 3);
            let k = r.int(-2, 2);
            assert!((-2..=2).contains(&k));
        }
    }
}
