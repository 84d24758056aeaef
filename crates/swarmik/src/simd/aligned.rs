//! Buffers whose first element sits on a 64-byte boundary (a cache line, and one AVX-512
//! register), so that the vector loops' full-width loads and stores never straddle two
//! cache lines.

use std::ops::{Deref, DerefMut};

/// Bytes of alignment.
const ALIGN: usize = 64;

/// `len` values of `T` starting on a 64-byte boundary: a `Vec` with room for the offset
/// to the first aligned element, read through that offset. Derefs to `[T]`.
#[derive(Debug)]
pub(crate) struct Aligned<T> {
    buf: Vec<T>,
    off: usize,
    len: usize,
}

impl<T: Clone> Aligned<T> {
    /// `len` copies of `value`.
    pub(crate) fn new(len: usize, value: T) -> Self {
        let size = std::mem::size_of::<T>().max(1);
        let extra = ALIGN.div_ceil(size);
        let buf = vec![value; len + extra];
        // `align_offset` may decline (usize::MAX) where it cannot compute an offset; the
        // buffer is then used unaligned, which is only slower.
        let off = match buf.as_ptr().align_offset(ALIGN) {
            o if o <= extra => o,
            _ => 0,
        };
        Self { buf, off, len }
    }

    /// The values of `v` repeated `n` times.
    pub(crate) fn repeat(v: &[T], n: usize) -> Self
    where
        T: Default,
    {
        let mut a = Self::new(v.len() * n, T::default());
        for (chunk, _) in a.chunks_mut(v.len().max(1)).zip(0..n) {
            chunk.clone_from_slice(v);
        }
        a
    }
}

impl<T> Deref for Aligned<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.buf[self.off..self.off + self.len]
    }
}

impl<T> DerefMut for Aligned<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.buf[self.off..self.off + self.len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_start_on_a_cache_line_and_hold_what_was_asked() {
        for len in [0usize, 1, 7, 8, 17, 680, 1409] {
            let a = Aligned::new(len, 1.5f64);
            assert_eq!(a.len(), len);
            assert!(a.iter().all(|&x| x == 1.5));
            assert_eq!(a.as_ptr() as usize % ALIGN, 0, "f64, len {len}");
            let w = Aligned::new(len, 7u32);
            assert_eq!(w.len(), len);
            assert_eq!(w.as_ptr() as usize % ALIGN, 0, "u32, len {len}");
        }
        let t = Aligned::repeat(&[1.0, 2.0, 3.0], 4);
        assert_eq!(&t[..], &[1.0, 2.0, 3.0].repeat(4)[..]);
        assert_eq!(t.as_ptr() as usize % ALIGN, 0);
    }
}
