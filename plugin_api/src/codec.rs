//! Little-endian byte messages: the frames between a registry and its plugin host, and the
//! chunks of the command-line tool's MPI engine.
//!
//! Integers are little-endian, `f64`s travel as their bit patterns (so numbers cross bit for
//! bit), strings carry a `u32` length and byte blocks a `u64` length. Every read checks the
//! length: a cut or lying message is a [`DecodeError`], never a panic or an allocation of the
//! length it claims.
//!
//! ```
//! use towsteer_plugin_api::codec::{Reader, Writer};
//! let mut w = Writer::default();
//! w.u64(3).f64(1.0 / 3.0).str("lhs").bytes(b"\x00\x01");
//! let mut r = Reader::new(w.as_slice());
//! assert_eq!(r.u64(), Ok(3));
//! assert_eq!(r.f64().map(f64::to_bits), Ok((1.0f64 / 3.0).to_bits()));
//! assert_eq!(r.str().as_deref(), Ok("lhs"));
//! assert_eq!(r.bytes(), Ok(&b"\x00\x01"[..]));
//! assert!(r.end().is_ok());
//! assert!(r.u8().is_err());
//! ```

use thiserror::Error;

/// Why a message does not read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum DecodeError {
    /// A field that runs past the end of the message.
    #[error("a field of {needed} bytes past the end of the message ({left} left)")]
    PastEnd {
        /// The field's size.
        needed: usize,
        /// The bytes left in the message.
        left: usize,
    },
    /// A count or length that does not fit in this machine's `usize`.
    #[error("a count of {0} that does not fit")]
    Count(u64),
    /// A string that is not UTF-8.
    #[error("a string not UTF-8")]
    NotUtf8,
    /// Bytes left over after the last field.
    #[error("{0} unexpected bytes at the end")]
    Trailing(usize),
}

impl From<DecodeError> for String {
    fn from(e: DecodeError) -> Self {
        e.to_string()
    }
}

/// A message being written.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Writer(Vec<u8>);

impl Writer {
    /// An empty message with room for `capacity` bytes.
    pub fn with_capacity(capacity: usize) -> Self {
        Self(Vec::with_capacity(capacity))
    }

    /// A byte.
    pub fn u8(&mut self, x: u8) -> &mut Self {
        self.0.push(x);
        self
    }

    /// A little-endian `u32`.
    pub fn u32(&mut self, x: u32) -> &mut Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }

    /// A little-endian `u64`.
    pub fn u64(&mut self, x: u64) -> &mut Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }

    /// An `f64` as its bit pattern.
    pub fn f64(&mut self, x: f64) -> &mut Self {
        self.u64(x.to_bits())
    }

    /// `f64`s one after the other (no length).
    pub fn f64s(&mut self, xs: &[f64]) -> &mut Self {
        self.0.reserve(xs.len() * 8);
        for &x in xs {
            self.f64(x);
        }
        self
    }

    /// A string: its `u32` length, then its UTF-8 bytes.
    pub fn str(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
        self
    }

    /// A byte block: its `u64` length, then the bytes.
    pub fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.u64(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }

    /// Overwrites the four bytes at `at` with `x` (a length prefix known only at the end).
    ///
    /// # Panics
    /// When `at + 4` is past the end of the message written so far.
    pub fn set_u32(&mut self, at: usize, x: u32) {
        self.0[at..at + 4].copy_from_slice(&x.to_le_bytes());
    }

    /// The bytes written.
    pub fn as_slice(&self) -> &[u8] {
        &self.0
    }

    /// The number of bytes written.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether nothing was written.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The message.
    pub fn into_bytes(self) -> Vec<u8> {
        self.0
    }
}

/// A message being read.
#[derive(Debug, Clone, Copy)]
pub struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    /// A reader of `bytes` from the start.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self(bytes)
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        if self.0.len() < n {
            return Err(DecodeError::PastEnd {
                needed: n,
                left: self.0.len(),
            });
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        let mut out = [0; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    /// A byte.
    pub fn u8(&mut self) -> Result<u8, DecodeError> {
        Ok(self.take(1)?[0])
    }

    /// A little-endian `u32`.
    pub fn u32(&mut self) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    /// A little-endian `u64`.
    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    /// A `u64` count as a `usize`.
    pub fn usize(&mut self) -> Result<usize, DecodeError> {
        let n = self.u64()?;
        usize::try_from(n).map_err(|_| DecodeError::Count(n))
    }

    /// An `f64` from its bit pattern.
    pub fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_bits(self.u64()?))
    }

    /// `out.len()` `f64`s into `out`.
    pub fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), DecodeError> {
        let needed = out
            .len()
            .checked_mul(8)
            .ok_or(DecodeError::Count(out.len() as u64))?;
        let bytes = self.take(needed)?;
        for (o, b) in out.iter_mut().zip(bytes.chunks_exact(8)) {
            let mut x = [0; 8];
            x.copy_from_slice(b);
            *o = f64::from_bits(u64::from_le_bytes(x));
        }
        Ok(())
    }

    /// A string written by [`Writer::str`].
    pub fn str(&mut self) -> Result<String, DecodeError> {
        let n = self.u32()?;
        let n = usize::try_from(n).map_err(|_| DecodeError::Count(u64::from(n)))?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| DecodeError::NotUtf8)
    }

    /// A byte block written by [`Writer::bytes`].
    pub fn bytes(&mut self) -> Result<&'a [u8], DecodeError> {
        let n = self.usize()?;
        self.take(n)
    }

    /// The bytes not read yet.
    pub fn rest(&self) -> &'a [u8] {
        self.0
    }

    /// Checks that every byte was read.
    pub fn end(&self) -> Result<(), DecodeError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(DecodeError::Trailing(self.0.len()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_round_trips_bit_for_bit() {
        let xs = [1.0 / 3.0, -0.0, f64::MIN_POSITIVE, f64::NAN, 7e-300];
        let mut w = Writer::default();
        w.u8(7)
            .u32(u32::MAX)
            .u64(u64::MAX)
            .f64s(&xs)
            .str("ünïcode")
            .bytes(&[0, 255]);
        let mut r = Reader::new(w.as_slice());
        assert_eq!(r.u8(), Ok(7));
        assert_eq!(r.u32(), Ok(u32::MAX));
        assert_eq!(r.u64(), Ok(u64::MAX));
        let mut back = [0.0; 5];
        r.f64s_into(&mut back).unwrap();
        for (a, b) in xs.iter().zip(back) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(r.str().as_deref(), Ok("ünïcode"));
        assert_eq!(r.bytes(), Ok(&[0u8, 255][..]));
        assert_eq!(r.end(), Ok(()));
    }

    #[test]
    fn a_cut_or_lying_message_is_an_error_not_a_panic() {
        let mut w = Writer::default();
        w.u64(9).str("name").bytes(b"abc");
        let bytes = w.into_bytes();
        for cut in 0..bytes.len() {
            let mut r = Reader::new(&bytes[..cut]);
            let read = (|| {
                r.u64()?;
                r.str()?;
                r.bytes().map(|_| ())
            })();
            assert!(read.is_err(), "cut at {cut}");
        }
        // A length prefix that claims more than the message holds.
        let mut lie = Writer::default();
        lie.u64(u64::MAX);
        let err = Reader::new(lie.as_slice()).bytes().unwrap_err();
        assert!(matches!(
            err,
            DecodeError::PastEnd { .. } | DecodeError::Count(_)
        ));
        assert_eq!(
            Reader::new(&[1, 2]).end(),
            Err(DecodeError::Trailing(2)),
            "trailing bytes"
        );
    }

    #[test]
    fn a_length_prefix_is_set_at_the_end() {
        let mut w = Writer::default();
        w.u32(0).u8(5).u8(6);
        w.set_u32(0, (w.len() - 4) as u32);
        assert_eq!(w.as_slice(), [2, 0, 0, 0, 5, 6]);
    }
}
