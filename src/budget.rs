//! What the machine can hold: every count a user gives (stations, samples, population,
//! generations, sweep speeds) is checked against the memory it needs before any work, and a
//! count past the bound is refused with the bound and the memory it would need, instead of an
//! abort on allocation or a machine that runs out of memory.
//!
//! The memory available is the kernel's estimate `MemAvailable` (`/proc/meminfo`), or
//! `TOWSTEER_MEMORY_LIMIT` (bytes, or with a suffix K, M, G, T) when that is set and smaller;
//! where neither can be read, 4 GiB.

use crate::messages::num;
use crate::Failure;

/// The environment variable that caps the memory a command may plan to use.
pub const MEMORY_LIMIT_VAR: &str = "TOWSTEER_MEMORY_LIMIT";

/// The memory assumed where the machine's cannot be read (bytes).
const FALLBACK: u64 = 4 << 30;

/// Bytes from a size such as `8G`, `512M`, `1000000`.
fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let (digits, scale) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let scale: u64 = match c.to_ascii_uppercase() {
                'K' => 1 << 10,
                'M' => 1 << 20,
                'G' => 1 << 30,
                'T' => 1 << 40,
                _ => return None,
            };
            (&t[..i], scale)
        }
        _ => (t, 1),
    };
    digits.trim().parse::<u64>().ok()?.checked_mul(scale)
}

/// The machine's available memory (bytes), from `/proc/meminfo`.
fn machine() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// The memory a command may plan to use (bytes), or the reason `TOWSTEER_MEMORY_LIMIT` is bad.
pub fn available() -> Result<u64, Failure> {
    let limit = match std::env::var(MEMORY_LIMIT_VAR) {
        Ok(text) => Some(parse_size(&text).ok_or_else(|| {
            Failure::input(format!(
                "{MEMORY_LIMIT_VAR} must be a size in bytes such as 8000000000 or 8G, got '{text}'"
            ))
        })?),
        Err(_) => None,
    };
    let machine = machine();
    Ok(match (machine, limit) {
        (Some(m), Some(l)) => m.min(l),
        (Some(m), None) => m,
        (None, Some(l)) => l,
        (None, None) => FALLBACK,
    })
}

/// A size for a message: "37.7 GB", "820 KB".
pub fn bytes(b: f64) -> String {
    let units = [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("KB", 1e3)];
    for (unit, scale) in units {
        if b >= scale {
            return format!("{} {unit}", num((b / scale * 10.0).round() / 10.0));
        }
    }
    format!("{} bytes", num(b.round()))
}

/// Refuses `subject` ("--stations 4294967296"), `count` items of `each` bytes (`what`: "a
/// station at M = 12"), when they do not fit in the memory available, saying how much they would
/// need and how many fit.
pub fn check(subject: &str, count: u64, each: f64, what: &str) -> Result<(), Failure> {
    let need = count as f64 * each;
    let have = available()? as f64;
    if need <= have {
        return Ok(());
    }
    let most = (have / each).floor();
    Err(Failure::input(format!(
        "{subject} would need about {} ({} for {what}), and this machine has {} available ({MEMORY_LIMIT_VAR} caps it): at most {} fit",
        bytes(need),
        bytes(each),
        bytes(have),
        num(most)
    )))
}

/// The bytes one design of a batch costs while it is evaluated (the design, its sample point,
/// its result and its place in the report), for a half stack of `plies` plies: 256 bytes and 8
/// a ply, above the 183 bytes a sample measured for three plies (peak resident memory of
/// `robust` with 1,000 and 200,000 samples).
pub fn per_design(plies: usize) -> f64 {
    256.0 + 8.0 * plies as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_with_their_suffixes() {
        assert_eq!(parse_size("8G"), Some(8 << 30));
        assert_eq!(parse_size(" 512m "), Some(512 << 20));
        assert_eq!(parse_size("1000"), Some(1000));
        assert_eq!(parse_size("lots"), None);
        assert_eq!(parse_size("99999999999T"), None);
    }

    #[test]
    fn sizes_print_with_their_unit() {
        assert_eq!(bytes(37.72e9), "37.7 GB");
        assert_eq!(bytes(820.0), "820 bytes");
        assert_eq!(bytes(1.5e13), "15 TB");
    }
}
