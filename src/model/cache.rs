//! The on-disk cache of off-line tables: a versioned, checksummed, atomically written file.
//!
//! # Format (version 1)
//! All integers little-endian.
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `b"WRTCACHE"` |
//! | 4 | format version, `u32` ([`FORMAT_VERSION`]) |
//! | 32 | key: SHA-256 of everything that affects the contents (see [`CacheKey`]) |
//! | 8 | payload length, `u64` |
//! | 32 | SHA-256 of the payload |
//! | n | payload: the value in `postcard` encoding |
//!
//! A file whose magic, version, key, length or checksum does not match, or whose payload does
//! not decode, is never used: [`load`] says which, and the caller rebuilds. Writes go to a
//! temporary file in the same folder that is renamed over the target, so a crash leaves either
//! the old file or the new one, never half of one.

use crate::{Error, Result};
use serde::Serialize;
use serde::de::DeserializeOwned;
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The default folder of cached tables: `$XDG_CACHE_HOME/wrt`, else `~/.cache/wrt`, else
/// `.cache/wrt` in the working directory.
pub fn default_dir() -> PathBuf {
    std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(|| PathBuf::from(".cache"))
        .join("wrt")
}

/// The cache format version; bump it whenever the layout or any cached type changes.
pub const FORMAT_VERSION: u32 = 1;

const MAGIC: &[u8; 8] = b"WRTCACHE";
const HEADER: usize = 8 + 4 + 32 + 8 + 32;

/// The identity of a cached value: a hash over every input that affects it (model files, object,
/// trajectory, grid, simulator version...), fed in as labelled parts.
#[derive(Clone)]
pub struct CacheKey(Sha256);

impl CacheKey {
    /// A key for values of kind `kind` (e.g. `"wrt-tables"`).
    pub fn new(kind: &str) -> Self {
        let mut h = Sha256::new();
        h.update(FORMAT_VERSION.to_le_bytes());
        let mut k = CacheKey(h);
        k.add("kind", kind.as_bytes());
        k
    }

    /// Adds one labelled input. Labels and lengths are hashed too, so parts cannot run together.
    pub fn add(&mut self, label: &str, bytes: &[u8]) -> &mut Self {
        for part in [label.as_bytes(), bytes] {
            self.0.update((part.len() as u64).to_le_bytes());
            self.0.update(part);
        }
        self
    }

    /// Adds a serialisable input by its `postcard` encoding.
    ///
    /// # Errors
    /// [`ErrorKind::Parse`](crate::ErrorKind::Parse) if the value cannot be encoded.
    pub fn add_value(&mut self, label: &str, value: &impl Serialize) -> Result<&mut Self> {
        let bytes = postcard::to_allocvec(value)
            .map_err(|e| Error::parse(format!("cache key part {label}"), e))?;
        Ok(self.add(label, &bytes))
    }

    /// The 32-byte digest.
    pub fn digest(&self) -> [u8; 32] {
        self.0.clone().finalize().into()
    }

    /// The digest in hex, for file names.
    pub fn hex(&self) -> String {
        self.digest().iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// Why a cache file was not used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Miss {
    /// There is no file.
    Absent,
    /// The file is from another format version.
    OtherVersion(u32),
    /// The file was built from other inputs.
    Stale,
    /// The file is damaged: truncated, wrong magic, bad checksum or undecodable payload.
    Corrupt(String),
}

/// Reads the value cached at `path` for `key`.
///
/// # Returns
/// `Ok(Ok(value))` on a hit, `Ok(Err(miss))` when the file is absent, stale or damaged (rebuild).
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) when the file exists but cannot be read.
pub fn load<T: DeserializeOwned>(
    path: &Path,
    key: &CacheKey,
) -> Result<std::result::Result<T, Miss>> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Err(Miss::Absent)),
        Err(e) => return Err(Error::io(path.display(), e)),
    };
    Ok(decode(&bytes, key))
}

fn decode<T: DeserializeOwned>(bytes: &[u8], key: &CacheKey) -> std::result::Result<T, Miss> {
    let corrupt = |why: &str| Miss::Corrupt(why.to_string());
    if bytes.len() < HEADER {
        return Err(corrupt("shorter than the header"));
    }
    if &bytes[..8] != MAGIC {
        return Err(corrupt("not a wrt cache file (bad magic)"));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(Miss::OtherVersion(version));
    }
    if bytes[12..44] != key.digest() {
        return Err(Miss::Stale);
    }
    let len = u64::from_le_bytes(bytes[44..52].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(corrupt(
            "payload length differs from the header (truncated?)",
        ));
    }
    let sum: [u8; 32] = Sha256::digest(payload).into();
    if bytes[52..84] != sum {
        return Err(corrupt("payload checksum mismatch"));
    }
    postcard::from_bytes(payload)
        .map_err(|e| Miss::Corrupt(format!("payload does not decode: {e}")))
}

/// Writes `value` to `path` for `key`, atomically (temporary file in the same folder, then rename).
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) naming the path, [`ErrorKind::Parse`](crate::ErrorKind::Parse)
/// if the value cannot be encoded.
pub fn store<T: Serialize>(path: &Path, key: &CacheKey, value: &T) -> Result<()> {
    let payload = postcard::to_allocvec(value)
        .map_err(|e| Error::parse(path.display(), format!("cannot encode: {e}")))?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir.display(), e))?;
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| Error::io(dir.display(), e))?;
    let sum: [u8; 32] = Sha256::digest(&payload).into();
    let io = |e| Error::io(path.display(), e);
    tmp.write_all(MAGIC).map_err(io)?;
    tmp.write_all(&FORMAT_VERSION.to_le_bytes()).map_err(io)?;
    tmp.write_all(&key.digest()).map_err(io)?;
    tmp.write_all(&(payload.len() as u64).to_le_bytes())
        .map_err(io)?;
    tmp.write_all(&sum).map_err(io)?;
    tmp.write_all(&payload).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path)
        .map_err(|e| Error::io(path.display(), e.error))?;
    Ok(())
}

/// The value cached at `path` for `key`, or, on any miss, the value `build` makes, stored there
/// for next time. Returns the value and the miss that made it rebuild (`None` on a hit).
///
/// # Errors
/// The errors of `build` and of [`store`]; [`ErrorKind::Io`](crate::ErrorKind::Io) when an
/// existing file cannot be read.
pub fn load_or_build<T: Serialize + DeserializeOwned>(
    path: &Path,
    key: &CacheKey,
    build: impl FnOnce() -> Result<T>,
) -> Result<(T, Option<Miss>)> {
    match load(path, key)? {
        Ok(v) => Ok((v, None)),
        Err(miss) => {
            let v = build()?;
            store(path, key, &v)?;
            Ok((v, Some(miss)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(v: &str) -> CacheKey {
        let mut k = CacheKey::new("test");
        k.add("input", v.as_bytes());
        k
    }

    #[test]
    fn round_trip_and_misses() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.bin");
        assert_eq!(
            load::<Vec<u32>>(&path, &key("a")).unwrap(),
            Err(Miss::Absent)
        );
        store(&path, &key("a"), &vec![1u32, 2, 3]).unwrap();
        assert_eq!(
            load::<Vec<u32>>(&path, &key("a")).unwrap(),
            Ok(vec![1, 2, 3])
        );
        assert_eq!(
            load::<Vec<u32>>(&path, &key("b")).unwrap(),
            Err(Miss::Stale)
        );
    }

    #[test]
    fn every_kind_of_damage_is_detected() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.bin");
        store(&path, &key("a"), &vec![7u64; 100]).unwrap();
        let good = std::fs::read(&path).unwrap();
        let mut flipped = good.clone();
        *flipped.last_mut().unwrap() ^= 1;
        let mut version = good.clone();
        version[8] = 9;
        type Expect = fn(&Miss) -> bool;
        let cases: Vec<(Vec<u8>, Expect)> = vec![
            (good[..good.len() - 3].to_vec(), |m| matches!(m, Miss::Corrupt(_))),
            (good[..10].to_vec(), |m| matches!(m, Miss::Corrupt(_))),
            (flipped, |m| matches!(m, Miss::Corrupt(w) if w.contains("checksum"))),
            (version, |m| matches!(m, Miss::OtherVersion(9))),
            (b"garbage garbage garbage garbage garbage garbage garbage garbage garbage garbage garb".to_vec(),
             |m| matches!(m, Miss::Corrupt(w) if w.contains("magic"))),
        ];
        for (bytes, expected) in cases {
            std::fs::write(&path, &bytes).unwrap();
            let miss = load::<Vec<u64>>(&path, &key("a")).unwrap().unwrap_err();
            assert!(expected(&miss), "{miss:?}");
        }
    }

    #[test]
    fn key_parts_do_not_run_together() {
        let mut a = CacheKey::new("k");
        a.add("x", b"ab").add("y", b"c");
        let mut b = CacheKey::new("k");
        b.add("x", b"a").add("y", b"bc");
        assert_ne!(a.digest(), b.digest());
    }
}
