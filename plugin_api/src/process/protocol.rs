//! The wire format between a registry and its plugin host: the tags, the length-prefixed frames
//! and the fields they carry (see the protocol in the docs of the parent module).

use std::io::{self, Read};

use crate::codec::{Reader, Writer};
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

/// A frame being written: a `u32` length prefix (filled in by [`Frame::finish`]), the tag, and
/// the fields in the shared codec.
pub(super) struct Frame(Writer);

impl Frame {
    pub(super) fn new(tag: u8) -> Self {
        let mut w = Writer::with_capacity(64);
        w.u32(0).u8(tag);
        Self(w)
    }
    pub(super) fn u8(&mut self, x: u8) -> &mut Self {
        self.0.u8(x);
        self
    }
    pub(super) fn u32(&mut self, x: u32) -> &mut Self {
        self.0.u32(x);
        self
    }
    pub(super) fn u64(&mut self, x: u64) -> &mut Self {
        self.0.u64(x);
        self
    }
    pub(super) fn f64s(&mut self, xs: &[f64]) -> &mut Self {
        self.0.f64s(xs);
        self
    }
    pub(super) fn str(&mut self, s: &str) -> &mut Self {
        self.0.str(s);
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
        self.0.set_u32(0, len);
        self.0.as_slice()
    }
}

/// Reads the fields of a payload with the shared codec; every read checks the length, and a
/// failure is the message the protocol reports.
pub(super) struct Fields<'a>(Reader<'a>);

impl<'a> Fields<'a> {
    pub(super) fn new(payload: &'a [u8]) -> Self {
        Self(Reader::new(payload))
    }
    pub(super) fn u8(&mut self) -> Result<u8, String> {
        Ok(self.0.u8()?)
    }
    pub(super) fn u32(&mut self) -> Result<u32, String> {
        Ok(self.0.u32()?)
    }
    pub(super) fn u64(&mut self) -> Result<u64, String> {
        Ok(self.0.u64()?)
    }
    pub(super) fn usize(&mut self) -> Result<usize, String> {
        Ok(self.0.usize()?)
    }
    pub(super) fn str(&mut self) -> Result<String, String> {
        Ok(self.0.str()?)
    }
    pub(super) fn sample(&mut self) -> Result<StabilitySample, String> {
        Ok(StabilitySample {
            instability_speed: self.0.f64()?,
            flutter_speed: self.0.f64()?,
            divergence_speed: self.0.f64()?,
            v_max: self.0.f64()?,
        })
    }
    /// `out.len()` f64 into `out`.
    pub(super) fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), String> {
        Ok(self.0.f64s_into(out)?)
    }
    pub(super) fn end(&self) -> Result<(), String> {
        Ok(self.0.end()?)
    }
    /// The bytes not read yet.
    pub(super) fn left(&self) -> usize {
        self.0.rest().len()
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
    let len = Reader::new(&len)
        .u32()
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))? as usize;
    let mut payload = Vec::with_capacity(len.min(1 << 20));
    r.take(len as u64).read_to_end(&mut payload)?;
    if payload.len() != len {
        return Err(io::ErrorKind::UnexpectedEof.into());
    }
    Ok(Some(payload))
}

/// The value names and senses of a `CREATED` answer.
pub(super) fn parse_created(payload: &[u8]) -> Result<Vec<(String, Sense)>, String> {
    let mut f = Fields::new(payload);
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
    let mut f = Fields::new(payload);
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
