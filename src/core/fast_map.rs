//! [`FastMap`]: a `HashMap` for the mesh builders' integer keys (lattice cells, point and edge
//! indices), with a multiply-rotate hasher instead of std's SipHash. SipHash resists keys an
//! attacker picks; these keys come from the geometry, and hashing them was a tenth of building
//! a detail-256 mesh. Lookups only: nothing iterates these maps, so the hasher never shows in
//! what is built.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A `HashMap` with [`WordHasher`].
pub(crate) type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<WordHasher>>;

/// A new, empty [`FastMap`] with room for `capacity` entries.
pub(crate) fn with_capacity<K, V>(capacity: usize) -> FastMap<K, V> {
    FastMap::with_capacity_and_hasher(capacity, Default::default())
}

/// Folds each word into the state by xor, then a multiply by an odd constant and a rotation (the
/// scheme of rustc's FxHasher): fast for short integer keys, deterministic.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct WordHasher(u64);

impl WordHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for WordHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for chunk in &mut chunks {
            self.add(u64::from_le_bytes(chunk.try_into().expect("8 bytes")));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut last = [0u8; 8];
            last[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(last));
        }
    }

    #[inline]
    fn write_u32(&mut self, v: u32) {
        self.add(u64::from(v));
    }

    #[inline]
    fn write_i32(&mut self, v: i32) {
        self.add(u64::from(v as u32));
    }

    #[inline]
    fn write_u64(&mut self, v: u64) {
        self.add(v);
    }

    #[inline]
    fn write_usize(&mut self, v: usize) {
        self.add(v as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_that_differ_hash_apart_and_lookups_find_them() {
        let mut map: FastMap<([i32; 3], [i32; 3]), u32> = with_capacity(16);
        let mut n = 0;
        for x in -3..=3 {
            for y in -3..=3 {
                map.insert(([x, y, 0], [y, x, 1]), n);
                n += 1;
            }
        }
        assert_eq!(map.len(), 49);
        assert_eq!(map[&([-3, 2, 0], [2, -3, 1])], 5);
        let h = |k: (u32, u32)| {
            let mut s = WordHasher::default();
            std::hash::Hash::hash(&k, &mut s);
            s.finish()
        };
        assert_ne!(h((1, 2)), h((2, 1)));
        assert_eq!(h((7, 9)), h((7, 9)), "deterministic");
    }
}
