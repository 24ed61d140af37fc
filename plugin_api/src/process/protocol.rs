//! The wire format between a registry and its plugin host: the tags, the length-prefixed frames
//! and the fields they carry (see the protocol in the docs of the parent module).

use std::io::{self, Read};

use crate::{PluginError, Sense, StabilitySample};

pub(super) const MAGIC: u32 = 0x4850_5354; // "TSPH"
pub(super) const PROTOCOL_VERSION: u32 = 1;

// Requests.
pub(super) const CREATE: u8 = 1;
pub(super) const DESTROY: u8 = 2;
pub(super) const SAMPLE: u8 = 3;
pub(super) const EVALUATE: u8 = 4;
// Answers.
pub(super) const HELLO: u8 = 0x81;
pub(super) const ERROR: u8 = 0x82;
pub(super) const CREATED: u8 = 0x83;
pub(super) const NUMBERS: u8 = 0x84;

pub(super) struct Frame(Vec<u8>);

impl Frame {
    pub(super) fn new(tag: u8) -> Self {
        let mut v = Vec::with_capacity(64);
        v.extend_from_slice(&[0; 4]);
        v.push(tag);
        Self(v)
    }
    pub(super) fn u8(&mut self, x: u8) -> &mut Self {
        self.0.push(x);
        self
    }
    pub(super) fn u32(&mut self, x: u32) -> &mut Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }
    pub(super) fn u64(&mut self, x: u64) -> &mut Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }
    pub(super) fn f64s(&mut self, xs: &[f64]) -> &mut Self {
        self.0.reserve(xs.len() * 8);
        for x in xs {
            self.0.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        self
    }
    pub(super) fn str(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
        self
    }
    pub(super) fn sample(&mut self, s: &StabilitySample) -> &mut Self {
        self.f64s(&[
            s.instability_speed,
            s.flutter_speed,
            s.divergence_speed,
            s.v_max,
        ])
    }
    /// The bytes to write: the length prefix filled in.
    pub(super) fn finish(&mut self) -> &[u8] {
        let len = (self.0.len() - 4) as u32;
        self.0[..4].copy_from_slice(&len.to_le_bytes());
        &self.0
    }
}

/// Reads the fields of a payload; every read checks the length.
pub(super) struct Fields<'a>(pub(super) &'a [u8]);

impl<'a> Fields<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err(format!("a field of {n} bytes past the end of the message"));
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    pub(super) fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    pub(super) fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or([0; 4]),
        ))
    }
    pub(super) fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }
    pub(super) fn usize(&mut self) -> Result<usize, String> {
        usize::try_from(self.u64()?).map_err(|_| "a count that does not fit".to_string())
    }
    pub(super) fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub(super) fn str(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| "a string not UTF-8".to_string())
    }
    pub(super) fn sample(&mut self) -> Result<StabilitySample, String> {
        Ok(StabilitySample {
            instability_speed: self.f64()?,
            flutter_speed: self.f64()?,
            divergence_speed: self.f64()?,
            v_max: self.f64()?,
        })
    }
    /// `n` f64 into `out`.
    pub(super) fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), String> {
        let bytes = self.take(out.len() * 8)?;
        for (o, b) in out.iter_mut().zip(bytes.chunks_exact(8)) {
            *o = f64::from_bits(u64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
        }
        Ok(())
    }
    pub(super) fn end(&self) -> Result<(), String> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(format!("{} unexpected bytes at the end", self.0.len()))
        }
    }
}

pub(super) fn put_error(e: &PluginError) -> Frame {
    let mut f = Frame::new(ERROR);
    match e {
        PluginError::Load { path, message } => f.u8(1).str(path).str(message),
        PluginError::Strategy { strategy, message } => f.u8(0).str(strategy).str(message),
        other => f.u8(0).str("").str(&other.to_string()),
    };
    f
}

pub(super) fn get_error(f: &mut Fields) -> Result<PluginError, String> {
    let tag = f.u8()?;
    let (a, b) = (f.str()?, f.str()?);
    f.end()?;
    Ok(match tag {
        1 => PluginError::Load {
            path: a,
            message: b,
        },
        _ => PluginError::Strategy {
            strategy: a,
            message: b,
        },
    })
}

/// Reads one frame's payload; `None` at a clean end of the stream. The payload grows as bytes
/// arrive, so a lying length prefix costs no allocation.
pub(super) fn read_frame(r: &mut impl Read) -> io::Result<Option<Vec<u8>>> {
    let mut len = [0u8; 4];
    match r.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    let len = u32::from_le_bytes(len) as usize;
    let mut payload = Vec::with_capacity(len.min(1 << 20));
    r.take(len as u64).read_to_end(&mut payload)?;
    if payload.len() != len {
        return Err(io::ErrorKind::UnexpectedEof.into());
    }
    Ok(Some(payload))
}

/// The value names and senses of a `CREATED` answer.
pub(super) fn parse_created(payload: &[u8]) -> Result<Vec<(String, Sense)>, String> {
    let mut f = Fields(payload);
    if f.u8()? != CREATED {
        return Err("not CREATED".to_string());
    }
    let n = f.u32()?;
    let mut values = Vec::new();
    for _ in 0..n {
        let v = f.str()?;
        let sense = if f.u8()? == 0 {
            Sense::Maximise
        } else {
            Sense::Minimise
        };
        values.push((v, sense));
    }
    f.end()?;
    Ok(values)
}

/// The numbers of a `NUMBERS` answer into `out`, which must hold exactly as many.
pub(super) fn parse_numbers(payload: &[u8], out: &mut [f64]) -> Result<(), String> {
    let mut f = Fields(payload);
    if f.u8()? != NUMBERS {
        return Err("not NUMBERS".to_string());
    }
    let n = f.usize()?;
    if n != out.len() {
        return Err(format!("{n} numbers, expected {}", out.len()));
    }
    f.f64s_into(out)?;
    f.end()
}

pub(super) fn numbers(xs: &[f64]) -> Frame {
    let mut f = Frame::new(NUMBERS);
    f.u64(xs.len() as u64).f64s(xs);
    f
}
